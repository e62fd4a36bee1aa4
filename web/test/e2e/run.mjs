// End-to-end test of the front end in a real browser (Debian's chromium through
// playwright-core) against the real server, started here on a free port with a fresh
// data directory:
//   node test/e2e/run.mjs --server PATH/throwmap-server --static DIR --artifacts DIR
// Steps: load the page; load it again over a throttled link (5 Mbit/s, 80 ms) and see the
// robot drawn within 3 s and the page ready within 8 s; move a slider into a
// self-collision and see it flagged; build a small SRM, see its points drawn and change
// their opacity, subsample and the robot's visibility; bad input in every form marks its
// own field; plan the paper preset and see the trajectory, the verdict and the report
// (worst ratio first, a row click seeks); a 1000 m target keeps the robot in view; a
// failed plan clears the old one; play back, simulate and see the landing error; plots
// seek on click; reload and see plan, simulation and camera restored from the address;
// stored lists with delete; keyboard shortcuts, dark theme, collapsed side panel; a 2 x 2
// sweep drawn on the floor (colours, hover, a click loads the cell's plan and simulation);
// download a screenshot; no console errors anywhere. Screenshots of each view at
// 1440x900 and 1024x768 go to the artifacts directory. Exit code 0 only when every step
// passed.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { throttledLoad } from './throttle.mjs';

function arg(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  return i >= 0 ? process.argv[i + 1] : fallback;
}

const SERVER = arg('server', process.env.THROWMAP_SERVER);
const STATIC = path.resolve(arg('static', 'dist'));
const ARTIFACTS = path.resolve(arg('artifacts', 'test-artifacts'));
const CHROMIUM = arg('chromium', process.env.CHROMIUM || '/usr/bin/chromium');
const TOTAL_MS = Number(arg('total-ms', 240000));
const ONLY = arg('only', '');  // comma-separated step names (debugging)

if (!SERVER || !fs.existsSync(SERVER)) fail(`no server binary (--server): ${SERVER}`);
if (!fs.existsSync(path.join(STATIC, 'index.html'))) fail(`no built front end in ${STATIC} (run npm run build)`);
if (!fs.existsSync(CHROMIUM)) fail(`no chromium at ${CHROMIUM} (apt-get install chromium)`);
fs.mkdirSync(ARTIFACTS, { recursive: true });

function fail(msg) {
  console.error(`e2e: FAIL: ${msg}`);
  process.exit(1);
}

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'throwmap-e2e-'));
let server = null;
let browser = null;
const watchdog = setTimeout(() => { console.error(`e2e: FAIL: over the ${TOTAL_MS} ms budget`); cleanup(1); }, TOTAL_MS);

function cleanup(code) {
  clearTimeout(watchdog);
  const done = () => {
    if (server && server.exitCode === null) server.kill('SIGKILL');
    fs.rmSync(tmp, { recursive: true, force: true });
    process.exit(code);
  };
  if (browser) browser.close().catch(() => {}).finally(done);
  else done();
}

async function startServer() {
  const portFile = path.join(tmp, 'port');
  const log = fs.openSync(path.join(ARTIFACTS, 'server.log'), 'w');
  server = spawn(SERVER, ['--port', '0', '--port-file', portFile, '--data-dir', path.join(tmp, 'data'),
    '--static-dir', STATIC, '--threads', '2'], { stdio: ['ignore', log, log] });
  server.on('exit', (code, sig) => { if (code !== null || sig) console.error(`e2e: server exited (${code ?? sig})`); });
  const t0 = Date.now();
  while (Date.now() - t0 < 30000) {
    if (server.exitCode !== null) throw new Error(`the server exited with ${server.exitCode} (see server.log)`);
    if (fs.existsSync(portFile)) {
      const port = Number(fs.readFileSync(portFile, 'utf8').trim());
      if (port > 0) return port;
    }
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error('the server did not write its port within 30 s');
}

const BIG = { width: 1440, height: 900 };
const SMALL = { width: 1024, height: 768 };

// The robot's projected bounds: centre inside the view and its height in pixels.
const ROBOT_IN_VIEW = () => {
  const v = window.throwmap.viewer;
  const box = window.throwmap.robot.bounds();
  const h = v.renderer.domElement.clientHeight;
  const c = box.getCenter(box.min.clone()).project(v.camera);
  const top = box.min.clone().setZ(box.max.z).project(v.camera);
  const bottom = box.min.clone().project(v.camera);
  return { inside: Math.abs(c.x) < 1 && Math.abs(c.y) < 1 && c.z < 1, heightPx: Math.abs(top.y - bottom.y) / 2 * h, far: v.camera.far };
};

const results = [];
let currentStep = '';
async function step(name, ms, fn) {
  if (ONLY && !ONLY.split(',').includes(name)) return;
  currentStep = name;
  const t0 = Date.now();
  let timer;
  try {
    await Promise.race([fn(), new Promise((_, rej) => { timer = setTimeout(() => rej(new Error(`timed out after ${ms} ms`)), ms); })]);
    results.push({ name, ok: true, ms: Date.now() - t0 });
    console.log(`e2e: ok   ${name} (${Date.now() - t0} ms)`);
  } catch (e) {
    results.push({ name, ok: false, ms: Date.now() - t0, error: e.message });
    console.error(`e2e: FAIL ${name}: ${e.message}`);
    throw e;
  } finally {
    clearTimeout(timer);
  }
}

function expect(cond, msg) {
  if (!cond) throw new Error(msg);
}

async function main() {
  const port = await startServer();
  const base = `http://127.0.0.1:${port}/`;
  console.log(`e2e: server on ${base}`);
  browser = await chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--no-first-run'],
    // playwright gives the browser a fresh temporary profile itself (--user-data-dir is refused)
  });
  const context = await browser.newContext({ viewport: BIG, acceptDownloads: true });
  const page = await context.newPage();
  // Console errors fail the test, except the ones a step provokes on purpose (a 422).
  const consoleErrors = [];
  let allowed = null;  // (text, url) -> true for an expected error
  const watch = (p) => {
    p.on('console', (m) => {
      if (m.type() !== 'error') return;
      const url = m.location()?.url ?? '';
      if (allowed && allowed(m.text(), url)) return;
      consoleErrors.push(`[${currentStep}] ${m.text()} ${url}`);
    });
    p.on('pageerror', (e) => consoleErrors.push(`pageerror: ${e.message}`));
    p.on('requestfailed', (r) => consoleErrors.push(`[${currentStep}] request failed: ${r.method()} ${r.url()} ${r.failure()?.errorText}`));
  };
  watch(page);
  // Every view at both sizes: name-1440x900.png and name-1024x768.png.
  const shot = async (name) => {
    await page.waitForTimeout(150);
    await page.screenshot({ path: path.join(ARTIFACTS, `${name}-1440x900.png`) });
    await page.setViewportSize(SMALL);
    await page.waitForTimeout(400);  // the ResizeObserver re-renders the canvas
    await page.screenshot({ path: path.join(ARTIFACTS, `${name}-1024x768.png`) });
    await page.setViewportSize(BIG);
    await page.waitForTimeout(250);
  };
  const info = () => page.evaluate(() => window.throwmap.viewer.lastInfo);
  const fieldError = (form, name) => page.textContent(`${form} .field-error[data-for="${name}"]`);
  const ariaInvalid = (sel) => page.getAttribute(sel, 'aria-invalid');

  await step('load', 60000, async () => {
    await page.goto(base);
    await page.waitForFunction(() => document.body.dataset.ready, null, { timeout: 55000 });
    expect(await page.evaluate(() => document.body.dataset.ready) === 'true', `page did not start: ${await page.textContent('#status')}`);
    const urls = await page.evaluate(() => performance.getEntriesByType('resource').map((e) => e.name));
    expect(urls.every((u) => u.startsWith(base)), `a resource came from elsewhere: ${urls.find((u) => !u.startsWith(base))}`);
    const i = await info();
    expect(i.triangles > 10000, `the robot is not drawn (${i.triangles} triangles)`);
    expect(await page.$('#axes-triad line'), 'no axes triad');
    await shot('01-loaded');
  });

  await step('throttled-load', 40000, async () => {
    // A cold page in a fresh context over an emulated tunnel: 5 Mbit/s down and up, 80 ms.
    const report = await throttledLoad(browser, base, { viewport: BIG, watch, screenshot: path.join(ARTIFACTS, '01b-throttled-ready-1440x900.png') });
    fs.writeFileSync(path.join(ARTIFACTS, 'throttled-load.json'), JSON.stringify(report, null, 1));
    console.log(`e2e: throttled: robot pixels at ${Math.round(report.robot_pixels_ms)} ms, ready at ${Math.round(report.ready_ms)} ms; ` +
      `robot meshes ${report.bytes_robot_meshes.transfer} B over the wire (${report.bytes_robot_meshes.decoded} B decoded)`);
    expect(report.robot_pixels_ms !== null && report.robot_pixels_ms <= 3000,
      `the robot was not drawn within 3 s of navigation (first robot pixels: ${report.robot_pixels_ms} ms; ${report.samples} samples)`);
    expect(report.ready_ms <= 8000, `the page was not ready within 8 s (${report.ready_ms} ms)`);
    const shells = report.resources.find((e) => /meshes\.bin\?set=visual/.test(e.url));
    expect(shells && shells.encoded > 0 && shells.encoded < 0.5 * shells.decoded, `the shells were not sent compressed: ${JSON.stringify(shells)}`);
  });

  await step('collision', 30000, async () => {
    // Shoulder rolls of 3 deg clear both arms of the thighs (the zero pose touches them);
    // RSR at +10 deg then drives the right arm into the torso.
    const setJoint = (name, v) => page.evaluate(([n, x]) => {
      const s = document.getElementById(`joint-${n}`);
      s.value = String(x);
      s.dispatchEvent(new Event('input', { bubbles: true }));
    }, [name, v]);
    await setJoint('LSR', 0.05);
    await setJoint('RSR', -0.05);
    await page.waitForFunction(() => document.getElementById('collision-status').dataset.state === 'free', null, { timeout: 10000 });
    await setJoint('RSR', 0.17);
    await page.waitForFunction(() => document.getElementById('collision-status').dataset.state === 'collision', null, { timeout: 10000 });
    const pairs = await page.textContent('#collision-pairs');
    expect(/Torso ↔ Body_RS/.test(pairs), `the torso-arm contact is not listed: ${pairs}`);
    const red = await page.evaluate(() => [...window.throwmap.robot.colliding]);
    expect(red.includes('Body_RSR') && red.includes('Torso'), `colliding links are not highlighted: ${red}`);
    await page.selectOption('#display', 'both');
    await shot('02-collision');
    await page.selectOption('#display', 'visual');
    await setJoint('RSR', -0.05);
  });

  await step('field-error', 15000, async () => {
    allowed = (text, url) => /status of 422/.test(text) && /\/api\/srm$/.test(url);
    await page.fill('#srm-form input[name="samples"]', '0');
    await page.click('#srm-build');
    await page.waitForFunction(() => document.querySelector('#srm-form .field-error[data-for="samples"]').textContent.length > 0, null, { timeout: 10000 });
    const msg = await page.textContent('#srm-form .field-error[data-for="samples"]');
    expect(/at least|minimum|>=|must/.test(msg), `unexpected message for samples: ${msg}`);
    const cls = await page.getAttribute('#srm-form input[name="samples"]', 'class');
    expect(/invalid/.test(cls ?? ''), 'the samples input is not marked invalid');
    allowed = null;
  });

  await step('srm', 60000, async () => {
    await page.fill('#srm-form input[name="samples"]', '5000');
    await page.click('#srm-build');
    await page.waitForFunction(() => Number(document.getElementById('srm-info').dataset.points) > 0, null, { timeout: 55000 });
    const n = Number(await page.getAttribute('#srm-info', 'data-points'));
    expect(n > 1000 && n <= 5000, `unexpected point count ${n}`);
    await page.waitForFunction(() => window.throwmap.viewer.lastInfo.points > 0, null, { timeout: 10000 });
    expect((await info()).points === n, `drawn points ${(await info()).points} differ from the map's ${n}`);
    await page.selectOption('#srm-color', 'manipulability');
    await page.waitForFunction(() => document.querySelectorAll('#srm-legend .ramp').length === 1, null, { timeout: 15000 });
    await shot('03-srm');
    // point cloud controls: opacity, subsample, hide the robot
    await page.evaluate(() => { const o = document.getElementById('srm-opacity'); o.value = '0.3'; o.dispatchEvent(new Event('input')); });
    expect(await page.evaluate(() => window.throwmap.srm.points.material.opacity) === 0.3, 'opacity did not change');
    await page.selectOption('#srm-subsample', '10');
    await page.waitForFunction((m) => window.throwmap.viewer.lastInfo.points === m, Math.ceil(n / 10), { timeout: 5000 });
    const before = (await info()).triangles;
    await page.check('#srm-hide-robot');
    await page.waitForFunction((t) => window.throwmap.viewer.lastInfo.triangles < t / 2, before, { timeout: 5000 });
    expect(await page.evaluate(() => window.throwmap.robot.group.visible) === false, 'the robot is still visible');
    await shot('03b-srm-controls');
    await page.uncheck('#srm-hide-robot');
    await page.selectOption('#srm-subsample', '1');
    await page.click('#slab-fig2');
    await page.waitForFunction(() => Number(document.getElementById('slab-info').dataset.count) >= 0, null, { timeout: 5000 });
    // Fig. 2 as the paper draws it: orthographic along y, metres on the edges, the robot cut at the slab
    expect(await page.evaluate(() => window.throwmap.viewer.camera.isOrthographicCamera === true), 'the slab view is not orthographic');
    await page.waitForFunction(() => document.querySelectorAll('#metric-axes .tick').length > 4, null, { timeout: 5000 });
    const axesText = await page.textContent('#metric-axes');
    expect(/x \[m\]/.test(axesText) && /z \[m\]/.test(axesText), `the Fig. 2 axes are not x and z: ${axesText}`);
    expect(await page.evaluate(() => [...window.throwmap.robot.links.values()].every((l) => !l.visual || l.visual.userData.material.clippingPlanes.length === 1)),
      'the robot is not cut at the slab');
    await shot('04-srm-slab');
    // a negative thickness is an error next to the field, not a quiet 0 points
    await page.fill('#slab-thickness', '-0.01');
    await page.dispatchEvent('#slab-thickness', 'change');
    expect(/at least 0/.test(await page.textContent('#slab-error')), `no thickness error: ${await page.textContent('#slab-error')}`);
    expect(await ariaInvalid('#slab-thickness') === 'true', 'the thickness is not aria-invalid');
    await page.fill('#slab-thickness', '0.01');
    await page.dispatchEvent('#slab-thickness', 'change');
    await page.uncheck('#slab-on');
    expect(await page.evaluate(() => window.throwmap.viewer.camera.isPerspectiveCamera === true
      && [...window.throwmap.robot.links.values()].every((l) => !l.visual || l.visual.userData.material.clippingPlanes.length === 0)),
    'leaving the slab view did not restore the perspective view and the whole robot');
    await page.click('#cam-oblique');
  });

  await step('plan', 90000, async () => {
    await page.waitForFunction(() => document.querySelector('#plan-form input[name="target"]').value !== '', null, { timeout: 10000 });
    await page.click('#plan-run');
    await page.waitForFunction(() => ['ok', 'error', 'release_impossible', 'no_candidate'].includes(document.getElementById('plan-status').dataset.state), null, { timeout: 85000 });
    const state = await page.getAttribute('#plan-status', 'data-state');
    expect(state === 'ok', `planning ended with ${state}: ${await page.textContent('#plan-status')} ${await page.textContent('#plan-form .form-error')}`);
    const rows = await page.$$eval('#feasibility-table tbody tr', (r) => r.length);
    expect(rows > 0, 'the feasibility report has no rows');
    const phases = await page.evaluate(() => window.throwmap.viewer.overlays.get('plan').getObjectByName('phase-path').children.map((c) => c.userData.phase));
    for (const p of ['setup', 'velocity', 'stop']) expect(phases.includes(p), `phase ${p} is not drawn (${phases})`);
    // feasibility in plain words, in the status line
    const verdict = await page.getAttribute('#plan-status', 'data-verdict');
    const text = await page.textContent('#plan-status');
    expect(['executable', 'infeasible'].includes(verdict), `no verdict: ${text}`);
    expect(new RegExp(`^plan \\w+: ${verdict}`).test(text), `the status line does not say ${verdict}: ${text}`);
    if (verdict === 'infeasible') expect(/×|lands|limit/.test(text), `infeasible without a reason: ${text}`);
    // the x-limit column, worst first
    const ratios = await page.$$eval('#feasibility-table tbody tr', (r) => r.map((x) => x.dataset.ratio).filter((v) => v !== '').map(Number));
    expect(ratios.length > 0 && ratios.every((v, i) => i === 0 || v <= ratios[i - 1]), `the table is not sorted worst first: ${ratios}`);
    expect(/×/.test(await page.textContent('#feasibility-table tbody tr td.ratio')), 'no × ratio in the table');
    // the plan's map is not drawn over the path unless asked
    expect(!(await page.isChecked('#plan-show-map')), 'the plan map is drawn by default');
    // a row click seeks playback to its worst peak
    const row = await page.$('#feasibility-table tbody tr[tabindex]');
    if (row) {
      const tPeak = await row.evaluate((r) => Number(/t = ([\d.]+)/.exec(r.title)?.[1]));
      await row.click();
      const tNow = await page.evaluate(() => window.throwmap.playback.timeline.t);
      expect(Math.abs(tNow - tPeak) < 0.02, `the row click did not seek to ${tPeak} (at ${tNow})`);
    }
    await shot('05-plan');
  });

  await step('playback', 30000, async () => {
    const before = await page.textContent('#time');
    await page.click('#step-fwd');
    await page.click('#step-fwd');
    const after = await page.textContent('#time');
    const frameOf = (t) => Number(/frame (\d+)\//.exec(t)?.[1]);
    expect(frameOf(after) === Math.min(frameOf(before) + 2, Number(/\/(\d+)/.exec(after.split('frame')[1])?.[1])),
      `stepping did not move the timeline by two frames: ${before} -> ${after}`);
    await page.evaluate(() => window.throwmap.playback.seek(0));
    await page.selectOption('#speed', '2');
    await page.click('#play');
    await page.waitForFunction(() => !/frame 1\//.test(document.getElementById('time').textContent), null, { timeout: 20000 });
    await page.click('#play');  // pause
    await page.evaluate(() => { const s = document.getElementById('scrub'); s.value = '500'; s.dispatchEvent(new Event('input')); });
    await shot('06-playback');
  });

  await step('simulate', 120000, async () => {
    await page.click('#sim-run');
    await page.waitForFunction(() => ['done', 'error'].includes(document.getElementById('sim-status').dataset.state), null, { timeout: 115000 });
    const state = await page.getAttribute('#sim-status', 'data-state');
    expect(state === 'done', `simulation ended with ${state}: ${await page.textContent('#sim-status')}`);
    const err = await page.getAttribute('#landing-error', 'data-error');
    expect(err !== '' && Number.isFinite(Number(err)), `no landing error shown: ${await page.textContent('#landing-error')}`);
    expect(/landed [\d.]+ m from the target/.test(await page.textContent('#sim-status')), `sim status: ${await page.textContent('#sim-status')}`);
    const plots = await page.$$eval('#plots .uplot', (p) => p.length);
    expect(plots === 4, `expected 4 plots, got ${plots}`);
    // tick labels are short (no clipped "0,000") and the plot seeks on click
    const ticks = await page.$$eval('#plots .u-axis .u-value', (v) => v.map((x) => x.textContent));
    expect(ticks.every((t) => t.length <= 7), `long tick labels: ${ticks.filter((t) => t.length > 7)}`);
    await page.selectOption('#playback-source', 'simulation');
    const over = await page.$('#plots .uplot .u-over');
    const box = await over.boundingBox();
    await page.mouse.click(box.x + box.width * 0.5, box.y + box.height / 2);
    const tSeek = await page.evaluate(() => window.throwmap.playback.timeline.t);
    const tEnd = await page.evaluate(() => window.throwmap.playback.timeline.end);
    expect(tSeek > 0.3 * tEnd && tSeek < 0.7 * tEnd, `a click in the middle of a plot did not seek there (t = ${tSeek} of ${tEnd})`);
    await shot('07-simulation');
  });

  await step('sim-field-errors', 30000, async () => {
    // options.dt: a step that does not divide the command period is refused by the
    // server (a 422 naming options.dt): the dt field is marked, not the form.
    allowed = (text, url) => /status of 422/.test(text) && /\/api\/simulations$/.test(url);
    await page.fill('#sim-form input[name="dt"]', '0.0007');
    await page.click('#sim-run');
    await page.waitForFunction(() => document.getElementById('sim-status').dataset.state === 'error', null, { timeout: 20000 });
    const msg = await fieldError('#sim-form', 'dt');
    expect(msg.length > 0, `dt is not marked: status "${await page.textContent('#sim-status')}"`);
    expect(await ariaInvalid('#sim-form input[name="dt"]') === 'true', 'dt is not aria-invalid');
    // the old simulation is not left drawn or listed
    expect(await page.evaluate(() => !window.throwmap.viewer.overlays.has('simulation')), 'the old simulation is still drawn');
    // unparseable numbers ("1e") are an error, never sent as empty
    await page.fill('#sim-form input[name="dt"]', '');
    await page.focus('#sim-form input[name="bandwidth_hz"]');
    await page.keyboard.type('1e');
    await page.click('#sim-run');
    expect(/not a number/.test(await fieldError('#sim-form', 'bandwidth_hz')), 'badInput is not an error');
    await page.fill('#sim-form input[name="bandwidth_hz"]', '');
    allowed = null;
    // a diverged run (the servo unstable at this dt) is a failure, not a landing at 0, 0, 0
    await page.fill('#sim-form input[name="bandwidth_hz"]', '200');
    await page.fill('#sim-form input[name="dt"]', '0.005');
    // The implicit loop is stable at any gain, and with the torque limits the shutdown rule
    // switches a runaway joint off: the old explicit loop on ideal actuators diverges.
    await page.check('#sim-form input[name="explicit_velocity_loop"]');
    await page.check('#sim-form input[name="ideal"]');
    await page.click('#sim-run');
    await page.waitForFunction(() => ['done', 'error', 'failed'].includes(document.getElementById('sim-status').dataset.state), null, { timeout: 25000 });
    const st = await page.textContent('#sim-status');
    expect(await page.getAttribute('#sim-status', 'data-state') === 'failed' && /diverged/.test(st), `a diverged run is not shown as a failure: ${st}`);
    expect(await page.getAttribute('#landing-error', 'data-state') === 'failed', 'the landing error does not say failed');
    expect(/failed/.test(await page.textContent('#status')), `the status line does not say failed: ${await page.textContent('#status')}`);
    await shot('07b-simulation-diverged');
    await page.fill('#sim-form input[name="bandwidth_hz"]', '');
    await page.fill('#sim-form input[name="dt"]', '');
    await page.uncheck('#sim-form input[name="explicit_velocity_loop"]');
    await page.uncheck('#sim-form input[name="ideal"]');
    // simulate again so the reload step has a simulation to restore
    await page.click('#sim-run');
    await page.waitForFunction(() => ['done', 'error', 'failed'].includes(document.getElementById('sim-status').dataset.state), null, { timeout: 25000 });
    expect(await page.getAttribute('#sim-status', 'data-state') === 'done', `re-simulation: ${await page.textContent('#sim-status')}`);
  });

  await step('reload-restores', 60000, async () => {
    const before = await page.evaluate(() => ({ plan: window.throwmap.plan.id, sim: window.throwmap.sim.id, map: window.throwmap.srm.map?.id,
      cam: window.throwmap.viewer.cameraState() }));
    const hash = await page.evaluate(() => location.hash);
    expect(hash.includes(`plan=${before.plan}`) && hash.includes(`sim=${before.sim}`) && /cam=/.test(hash), `the address lacks the state: ${hash}`);
    await page.reload();
    await page.waitForFunction(() => document.body.dataset.ready, null, { timeout: 55000 });
    const after = await page.evaluate(() => ({ plan: window.throwmap.plan?.id, sim: window.throwmap.sim?.id, map: window.throwmap.srm.map?.id,
      cam: window.throwmap.viewer.cameraState() }));
    expect(after.plan === before.plan, `plan not restored: ${after.plan} vs ${before.plan}`);
    expect(after.sim === before.sim, `simulation not restored: ${after.sim} vs ${before.sim}`);
    expect(after.map === before.map, `map not restored: ${after.map} vs ${before.map}`);
    expect(after.cam.every((v, i) => Math.abs(v - before.cam[i]) < 1e-3), `camera not restored: ${after.cam} vs ${before.cam}`);
    expect(await page.getAttribute('#landing-error', 'data-error') !== '', 'the landing error is not shown after the reload');
    expect(await page.$$eval('#plots .uplot', (p) => p.length) === 4, 'the plots are not back after the reload');
    await shot('08-restored');
  });

  await step('plan-field-errors', 60000, async () => {
    allowed = (text, url) => /status of 4\d\d/.test(text) && /\/api\/plans$/.test(url);
    const planId = await page.evaluate(() => window.throwmap.plan.id);
    // badInput in the plan form
    await page.fill('#plan-form input[name="pitch_deg"]', '');
    await page.focus('#plan-form input[name="pitch_deg"]');
    await page.keyboard.type('1e');
    await page.click('#plan-run');
    expect(/not a number/.test(await fieldError('#plan-form', 'pitch_deg')), 'pitch badInput is not marked');
    expect(await ariaInvalid('#plan-form input[name="pitch_deg"]') === 'true', 'pitch is not aria-invalid');
    await page.click('#plan-load-preset');
    // a server-side 422 on request.* marks its own field; the old plan is cleared
    for (const [name, value] of [['t_e', '100'], ['T_r', '0'], ['ik.max_iterations', '0'], ['solutions', '0']]) {
      await page.click('#plan-load-preset');
      await page.fill(`#plan-form input[name="${name}"]`, value);
      await page.click('#plan-run');
      await page.waitForFunction(() => document.getElementById('plan-status').dataset.state === 'error', null, { timeout: 20000 });
      const m = await fieldError('#plan-form', name);
      expect(m.length > 0, `${name}=${value} is not marked: "${await page.textContent('#plan-status')}" / "${await page.textContent('#plan-form .form-error')}"`);
      expect(await page.evaluate(() => !window.throwmap.viewer.overlays.has('plan') && !document.querySelector('#feasibility-table')),
        'a failed plan left the old one drawn');
    }
    expect(await page.evaluate(() => window.throwmap.plan === null && !/plan=/.test(location.hash)), 'the failed plan is still the current one');
    allowed = null;
    await page.click('#plan-load-preset');
    expect(planId, 'no plan id');
  });

  await step('far-target', 60000, async () => {
    await page.click('#plan-load-preset');
    await page.fill('#plan-form input[name="target"]', '1000, 0, -1');
    allowed = (text, url) => /status of 4\d\d/.test(text) && /\/api\/plans$/.test(url);
    await page.click('#plan-run');
    await page.waitForFunction(() => ['ok', 'error', 'release_impossible', 'no_candidate', 'release_not_reachable'].includes(document.getElementById('plan-status').dataset.state)
      || document.getElementById('plan-status').dataset.verdict, null, { timeout: 55000 });
    allowed = null;
    await page.evaluate(() => window.throwmap.frameRobot([1000, 0, -1]));
    await page.click('#cam-oblique');
    await page.waitForTimeout(200);
    const v = await page.evaluate(ROBOT_IN_VIEW);
    expect(v.inside && v.heightPx > 60, `the robot is not in view with a 1000 m target: ${JSON.stringify(v)}`);
    await page.evaluate(() => window.throwmap.viewer.setTarget([1000, 0, -1]));
    await page.waitForFunction(() => !document.getElementById('target-hint').hidden, null, { timeout: 5000 });
    expect(/target \d+ m/.test(await page.textContent('#target-hint')), 'no hint where the far target is');
    await shot('09-far-target');
    await page.click('#plan-load-preset');
  });

  await step('stored-lists', 30000, async () => {
    await page.click('#stored-panel > summary');
    await page.waitForFunction(() => document.querySelectorAll('#stored-plans li[data-id]').length > 0 && document.querySelectorAll('#stored-simulations li[data-id]').length > 0, null, { timeout: 10000 });
    expect(await page.$$eval('#stored-maps li[data-id]', (l) => l.length) >= 1, 'no stored maps listed');
    const sims = await page.$$eval('#stored-simulations li[data-id]', (l) => l.map((x) => x.dataset.id));
    await page.click(`#stored-simulations li[data-id="${sims[sims.length - 1]}"] button.danger`);
    await page.waitForFunction((n) => document.querySelectorAll('#stored-simulations li[data-id]').length === n - 1, sims.length, { timeout: 10000 });
    const gone = (await page.request.get(`${base}api/simulations/${sims[sims.length - 1]}`)).status();
    expect(gone === 404, `the deleted simulation is still on the server (${gone})`);
    await shot('10-stored');
  });

  await step('keyboard-theme-layout', 30000, async () => {
    await page.click('#viewport canvas');  // focus off the inputs
    await page.keyboard.press('1');
    const dir = await page.evaluate(() => { const v = window.throwmap.viewer; const p = v.camera.position.clone().sub(v.controls.target).normalize(); return [p.x, p.y, p.z]; });
    expect(dir[0] > 0.95, `key 1 did not give the front view: ${dir}`);
    await page.keyboard.press('4');
    await page.keyboard.press('f');
    await page.keyboard.press('[');
    expect(await page.evaluate(() => document.body.classList.contains('sidebar-collapsed')), '[ did not collapse the side panel');
    const w = await page.evaluate(() => document.getElementById('viewport').clientWidth);
    expect(w > 1300, `the 3D view did not take the width (${w} px)`);
    await shot('11-sidebar-collapsed');
    await page.keyboard.press('[');
    await page.click('#theme-toggle');  // auto -> light
    await page.click('#theme-toggle');  // light -> dark
    expect(await page.evaluate(() => document.documentElement.dataset.theme) === 'dark', 'no dark theme');
    await shot('12-dark');
    await page.click('#theme-toggle');  // back to auto (light under a light system)
    // at 1024x768 with the plots open the 3D view keeps a usable height
    await page.setViewportSize(SMALL);
    await page.evaluate(() => { document.getElementById('plots-panel').open = true; });
    await page.waitForTimeout(300);
    const h = await page.evaluate(() => document.getElementById('viewport').clientHeight);
    expect(h >= 260, `the 3D view is ${h} px high at 1024x768 with the plots open`);
    await page.setViewportSize(BIG);
    // dark theme from the system preference
    const ctx = await browser.newContext({ viewport: BIG, colorScheme: 'dark' });
    const p = await ctx.newPage();
    watch(p);
    await p.goto(base);
    await p.waitForFunction(() => document.body.dataset.ready, null, { timeout: 30000 });
    expect(await p.evaluate(() => document.documentElement.dataset.theme) === 'dark', 'prefers-color-scheme: dark is not followed');
    await ctx.close();
  });

  await step('sweep', 200000, async () => {
    // A 2 x 2 sweep (2 Monte Carlo runs per target) through the page: cells on the floor, coloured from the results table,
    // grey where there is no plan; hover shows a cell, a click loads its plan and simulation.
    await page.evaluate(() => { document.getElementById('sweep-panel').open = true; });
    for (const [name, value] of [['x_min', '1.5'], ['x_max', '2'], ['x_n', '2'], ['y_min', '-0.2'], ['y_max', '0.2'], ['y_n', '2'],
      ['monte_carlo', '2'], ['max_candidates', '50']]) await page.fill(`#sweep-form input[name="${name}"]`, value);
    // bad input: marked on its own field, nothing submitted
    await page.fill('#sweep-form input[name="x_n"]', '');
    await page.click('#sweep-run');
    expect(/required/.test(await fieldError('#sweep-form', 'x_n')), `an empty x count is not marked: ${await fieldError('#sweep-form', 'x_n')}`);
    // the server's 422 for an empty grid (n = 0) lands on the count it names
    allowed = (text, url) => /status of 422/.test(text) && /\/api\/sweeps$/.test(url);
    await page.fill('#sweep-form input[name="x_n"]', '0');
    await page.click('#sweep-run');
    await page.waitForFunction(() => /^not run/.test(document.getElementById('sweep-progress-text').textContent), null, { timeout: 10000 });
    expect(/at least 1/.test(await fieldError('#sweep-form', 'x_n')), `n = 0 is not marked on x_n: ${await page.textContent('#sweep-progress-text')}`);
    expect(await ariaInvalid('#sweep-form input[name="x_n"]') === 'true', 'x_n is not aria-invalid');
    allowed = null;
    await page.fill('#sweep-form input[name="x_n"]', '2');
    await page.click('#sweep-run');
    await page.waitForFunction(() => document.getElementById('sweep-info').dataset.targets
      || ['failed', 'cancelled', 'interrupted'].includes(document.getElementById('sweep-progress-text').dataset.state)
      || (/^not run/.test(document.getElementById('sweep-progress-text').textContent) && !document.getElementById('sweep-run').disabled), null, { timeout: 180000 });
    expect(await page.getAttribute('#sweep-info', 'data-targets') === '4', `the sweep did not finish: ${await page.textContent('#sweep-progress-text')}`);
    const id = await page.evaluate(() => window.throwmap.sweep.sweep.id);
    expect((await page.evaluate(() => location.hash)).includes(`sweep=${id}`), 'the address lacks the sweep');
    const { rows } = await page.evaluate(async (sid) => (await fetch(`api/sweeps/${sid}/results`)).json(), id);
    expect(rows.length === 4, `the results have ${rows.length} rows`);
    const drawn = await page.evaluate(() => {
      const m = window.throwmap.viewer.scene.getObjectByName('sweep-cells');
      const p = m.geometry.getAttribute('position').array;
      const c = m.geometry.getAttribute('color').array;
      return [...Array(m.userData.cells).keys()].map((i) => ({
        x: (p[18 * i] + p[18 * i + 6]) / 2, y: (p[18 * i + 1] + p[18 * i + 7]) / 2, z: p[18 * i + 2], rgb: [c[18 * i], c[18 * i + 1], c[18 * i + 2]] }));
    });
    expect(drawn.length === 4, `${drawn.length} cells drawn`);
    const groundZ = await page.evaluate(() => window.throwmap.viewer.groundZ);
    rows.forEach((r, i) => {
      const d = drawn[i];
      expect(Math.abs(d.x - r.x) < 1e-3 && Math.abs(d.y - r.y) < 1e-3, `cell ${i} at ${d.x}, ${d.y}, its target at ${r.x}, ${r.y}`);
      expect(Math.abs(d.z - groundZ) < 0.02, `cell ${i} is not on the floor (z ${d.z}, floor ${groundZ})`);
      const grey = d.rgb.every((v) => Math.abs(v - 0.6) < 1e-6);
      const valued = r.status === 'ok' && Number.isFinite(r.margin);
      expect(grey === !valued, `cell ${i} (status ${r.status}, margin ${r.margin}) is ${grey ? '' : 'not '}grey`);
    });
    expect(await page.getAttribute('#sweep-legend', 'data-column') === 'margin', 'the legend is not the margin\'s');
    await page.selectOption('#sweep-color', 'sim_landing_error');
    const landed = rows.filter((r) => r.status === 'ok' && Number.isFinite(r.sim_landing_error)).length;
    expect(await page.getAttribute('#sweep-legend', 'data-valued') === String(landed), `the legend counts ${await page.getAttribute('#sweep-legend', 'data-valued')} landing errors, the table ${landed}`);
    await page.selectOption('#sweep-color', 'mc_p90_error');
    const scattered = rows.filter((r) => r.status === 'ok' && Number.isFinite(r.mc_p90_error)).length;
    expect(rows.every((r) => r.status !== 'ok' || r.mc_runs === 2), `Monte Carlo runs per planned target: ${rows.map((r) => r.mc_runs)}`);
    expect(await page.getAttribute('#sweep-legend', 'data-valued') === String(scattered), `the legend counts ${await page.getAttribute('#sweep-legend', 'data-valued')} p90 errors, the table ${scattered}`);
    await page.selectOption('#sweep-color', 'margin');
    // hover and click the cell of a planned target (else any), from above
    await page.click('#cam-top');
    const pick = Math.max(0, rows.findIndex((r) => r.status === 'ok'));
    const at = await page.evaluate(([x, y, z]) => {
      const v = window.throwmap.viewer;
      const r = v.renderer.domElement.getBoundingClientRect();
      const p = new (v.camera.position.constructor)(x, y, z).project(v.camera);
      return [r.left + ((p.x + 1) / 2) * r.width, r.top + ((1 - p.y) / 2) * r.height];
    }, [drawn[pick].x, drawn[pick].y, drawn[pick].z]);
    await page.mouse.move(at[0], at[1]);
    await page.waitForFunction(() => !document.getElementById('sweep-tip').hidden, null, { timeout: 5000 });
    expect(await page.getAttribute('#sweep-tip', 'data-index') === String(rows[pick].index), `the tip shows cell ${await page.getAttribute('#sweep-tip', 'data-index')}, not ${rows[pick].index}`);
    await shot('13-sweep');
    await page.mouse.click(at[0], at[1]);
    await page.waitForFunction(() => ['done', 'error'].includes(document.getElementById('sweep-cell-status').dataset.state), null, { timeout: 60000 });
    expect(await page.getAttribute('#sweep-cell-status', 'data-state') === 'done', `the cell plan failed: ${await page.textContent('#sweep-cell-status')}`);
    const planId = await page.getAttribute('#sweep-cell-status', 'data-plan');
    const shownPlan = await page.evaluate(() => ({ id: window.throwmap.plan?.id, target: window.throwmap.plan?.request?.target, status: window.throwmap.plan?.status }));
    expect(shownPlan.id === planId, `the plan panel shows ${shownPlan.id}, not the cell's ${planId}`);
    expect(Math.abs(shownPlan.target[0] - rows[pick].x) < 1e-9 && Math.abs(shownPlan.target[1] - rows[pick].y) < 1e-9, `the cell plan aims at ${shownPlan.target}`);
    expect(shownPlan.status === rows[pick].status, `the re-plan's status ${shownPlan.status} is not the sweep's ${rows[pick].status}`);
    if (shownPlan.status === 'ok') {
      await page.waitForFunction((pid) => window.throwmap.sim?.params?.plan === pid || window.throwmap.sim?.result?.plan === pid
        || ['error', 'failed'].includes(document.getElementById('sim-status').dataset.state), planId, { timeout: 60000 });
      expect(await page.getAttribute('#sim-status', 'data-state') === 'done', `the cell's simulation: ${await page.textContent('#sim-status')}`);
      if (rows[pick].sim_status === 'landed') {
        const err = Number(await page.getAttribute('#landing-error', 'data-error'));
        expect(Math.abs(err - rows[pick].sim_landing_error) < 1e-6, `the cell's simulation landed ${err} m off, the sweep's ${rows[pick].sim_landing_error} m`);
      }
    }
    await shot('14-sweep-cell');
    // a reload brings the sweep back from the address
    await page.reload();
    await page.waitForFunction(() => document.body.dataset.ready, null, { timeout: 55000 });
    await page.waitForFunction(() => window.throwmap.viewer.scene.getObjectByName('sweep-cells')?.userData.cells === 4, null, { timeout: 15000 });
    expect(await page.evaluate(() => window.throwmap.sweep.sweep.id) === id, 'the sweep is not restored');
    // a bigger sweep, cancelled while it runs
    await page.evaluate(() => { document.getElementById('sweep-panel').open = true; });
    for (const [name, value] of [['x_min', '1.5'], ['x_max', '3'], ['x_n', '6'], ['y_min', '-1'], ['y_max', '1'], ['y_n', '6'], ['max_candidates', '50']])
      await page.fill(`#sweep-form input[name="${name}"]`, value);
    await page.click('#sweep-run');
    await page.waitForFunction(() => ['queued', 'running'].includes(document.getElementById('sweep-progress-text').dataset.state), null, { timeout: 15000 });
    await page.click('#sweep-cancel');
    await page.waitForFunction(() => ['cancelled', 'done', 'failed'].includes(document.getElementById('sweep-progress-text').dataset.state), null, { timeout: 60000 });
    expect(await page.getAttribute('#sweep-progress-text', 'data-state') === 'cancelled', `the sweep was not cancelled: ${await page.textContent('#sweep-progress-text')}`);
    expect(!(await page.isDisabled('#sweep-run')), 'the run button stays disabled after the cancel');
  });

  await step('screenshot-download', 20000, async () => {
    const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 15000 }), page.click('#screenshot')]);
    const file = path.join(ARTIFACTS, 'viewer-download.png');
    await dl.saveAs(file);
    const head = fs.readFileSync(file).subarray(0, 8);
    expect(head.equals(Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a])), 'the screenshot is not a PNG');
  });

  await step('no-console-errors', 1000, async () => {
    expect(consoleErrors.length === 0, `console errors:\n  ${consoleErrors.join('\n  ')}`);
  });
}

main()
  .then(() => {
    fs.writeFileSync(path.join(ARTIFACTS, 'results.json'), JSON.stringify(results, null, 1));
    console.log(`e2e: all ${results.length} steps passed; screenshots in ${ARTIFACTS}`);
    cleanup(0);
  })
  .catch(async (e) => {
    fs.writeFileSync(path.join(ARTIFACTS, 'results.json'), JSON.stringify(results, null, 1));
    console.error(`e2e: FAIL: ${e.message}`);
    try {
      const pages = browser?.contexts()[0]?.pages() ?? [];
      if (pages[0]) await pages[0].screenshot({ path: path.join(ARTIFACTS, 'failure.png') });
    } catch { /* no page to capture */ }
    cleanup(1);
  });
