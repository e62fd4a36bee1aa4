// End-to-end test of the front end in a real browser (Debian's chromium through
// playwright-core) against the real server, started here on a free port with a fresh
// data directory:
//   node test/e2e/run.mjs --server PATH/throwmap-server --static DIR --artifacts DIR
// Steps: load the page, move a slider into a self-collision and see it flagged, build a
// small SRM and see its points drawn, show an API error next to its field, plan the
// paper preset and see the trajectory and the report, play it back, simulate and see
// the landing error, download a screenshot; no console errors anywhere. Screenshots go
// to the artifacts directory. Exit code 0 only when every step passed.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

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

const results = [];
async function step(name, ms, fn) {
  if (ONLY && !ONLY.split(',').includes(name)) return;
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
  const context = await browser.newContext({ viewport: { width: 1400, height: 900 }, acceptDownloads: true });
  const page = await context.newPage();
  // Console errors fail the test, except the ones a step provokes on purpose (a 422).
  const consoleErrors = [];
  let allowed = null;  // (text, url) -> true for an expected error
  page.on('console', (m) => {
    if (m.type() !== 'error') return;
    const url = m.location()?.url ?? '';
    if (allowed && allowed(m.text(), url)) return;
    consoleErrors.push(`${m.text()} ${url}`);
  });
  page.on('pageerror', (e) => consoleErrors.push(`pageerror: ${e.message}`));
  page.on('requestfailed', (r) => consoleErrors.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
  const shot = (name) => page.screenshot({ path: path.join(ARTIFACTS, `${name}.png`) });
  const info = () => page.evaluate(() => window.throwmap.viewer.lastInfo);

  await step('load', 60000, async () => {
    await page.goto(base);
    await page.waitForFunction(() => document.body.dataset.ready, null, { timeout: 55000 });
    expect(await page.evaluate(() => document.body.dataset.ready) === 'true', `page did not start: ${await page.textContent('#status')}`);
    const urls = await page.evaluate(() => performance.getEntriesByType('resource').map((e) => e.name));
    expect(urls.every((u) => u.startsWith(base)), `a resource came from elsewhere: ${urls.find((u) => !u.startsWith(base))}`);
    const i = await info();
    expect(i.triangles > 10000, `the robot is not drawn (${i.triangles} triangles)`);
    await shot('01-loaded');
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
    await page.click('#slab-fig2');
    await page.waitForFunction(() => Number(document.getElementById('slab-info').dataset.count) >= 0, null, { timeout: 5000 });
    await shot('04-srm-slab');
    await page.uncheck('#slab-on');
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
    await shot('05-plan');
  });

  await step('playback', 30000, async () => {
    const before = await page.textContent('#time');
    await page.click('#step-fwd');
    await page.click('#step-fwd');
    const after = await page.textContent('#time');
    expect(before !== after && /frame 3\//.test(after), `stepping did not move the timeline: ${before} -> ${after}`);
    await page.selectOption('#speed', '2');
    await page.click('#play');
    await page.waitForFunction(() => !/frame [123]\//.test(document.getElementById('time').textContent), null, { timeout: 20000 });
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
    const plots = await page.$$eval('#plots .uplot', (p) => p.length);
    expect(plots === 4, `expected 4 plots, got ${plots}`);
    await shot('07-simulation');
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
