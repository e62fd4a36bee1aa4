// Wires the panels together. The page is a thin viewer: every pose, collision, map, plan
// and simulation comes from the server; this file only routes data between modules.
import * as THREE from 'three';
import './style.css';
import { Api } from './api.js';
import { formatBytes } from './buffers.js';
import { fitBox } from './camera_fit.js';
import { $, download, el } from './dom.js';
import { describeError } from './errors.js';
import { formatHashState, parseHashState } from './hash_state.js';
import { JointPanel } from './joints.js';
import { PlanPanel } from './plan.js';
import { PlaybackBar } from './playback.js';
import { PlotsPanel } from './plots.js';
import { buildLinkShapes, RobotView, SET_COLORS } from './robot.js';
import { SimPanel } from './sim.js';
import { SrmPanel } from './srm.js';
import { StoredPanel } from './stored.js';
import { SweepPanel } from './sweep.js';
import { PRESET_NAMES, Viewer } from './viewer.js';

const api = new Api();
const statusBar = $('#status');
const say = (text, kind = 'info') => {
  statusBar.textContent = text;
  statusBar.title = text;
  statusBar.dataset.kind = kind;
};
window.addEventListener('unhandledrejection', (e) => say(describeError(e.reason), 'error'));

function tokenBox() {
  const input = el('input', { type: 'password', id: 'token', placeholder: 'bearer token', autocomplete: 'off', 'aria-label': 'bearer token' });
  const box = el('form', { class: 'token-box', onsubmit: (e) => { e.preventDefault(); api.setToken(input.value); location.reload(); } },
    el('label', {}, 'this server needs a token: ', input), el('button', { type: 'submit', text: 'use' }));
  $('header').append(box);
}
api.onUnauthorized = () => { if (!$('.token-box')) tokenBox(); };

// Theme: 'auto' follows prefers-color-scheme; the choice is kept in localStorage.
const THEME_KEY = 'throwmap.theme';
const darkQuery = window.matchMedia?.('(prefers-color-scheme: dark)');
const readStorage = (k) => { try { return localStorage.getItem(k); } catch { return null; } };  // storage may be off
let themeChoice = readStorage(THEME_KEY) || 'auto';
let onTheme = () => {};
function applyTheme() {
  const dark = themeChoice === 'dark' || (themeChoice === 'auto' && darkQuery?.matches);
  document.documentElement.dataset.theme = dark ? 'dark' : 'light';
  $('#theme-toggle').textContent = `theme: ${themeChoice}`;
  onTheme(dark ? 'dark' : 'light');
}
function cycleTheme() {
  themeChoice = { auto: 'light', light: 'dark', dark: 'auto' }[themeChoice] ?? 'auto';
  try { localStorage.setItem(THEME_KEY, themeChoice); } catch { /* kept for this page only */ }
  applyTheme();
}
$('#theme-toggle').addEventListener('click', cycleTheme);
darkQuery?.addEventListener?.('change', applyTheme);
applyTheme();

function toggleSidebar(force) {
  const collapsed = document.body.classList.toggle('sidebar-collapsed', force);
  $('#sidebar-toggle').setAttribute('aria-expanded', String(!collapsed));
}
$('#sidebar-toggle').addEventListener('click', () => toggleSidebar());
function toggleHelp() {
  const help = $('#help');
  help.hidden = !help.hidden;
  $('#help-toggle').setAttribute('aria-expanded', String(!help.hidden));
}
$('#help-toggle').addEventListener('click', toggleHelp);
for (const b of document.querySelectorAll('[data-jump]')) {
  b.addEventListener('click', () => {
    const d = document.getElementById(b.dataset.jump);
    d.open = true;
    d.scrollIntoView({ block: 'start' });
    d.querySelector('summary')?.focus();
  });
}

// Header progress for the big downloads (shell meshes).
function loadProgress(label) {
  const box = $('#load-progress');
  box.hidden = false;
  return {
    update(n, total) {
      if (total) $('#load-bar').value = n / total;
      else $('#load-bar').removeAttribute('value');
      $('#load-text').textContent = `${label} ${formatBytes(n, total)}`;
    },
    done() { box.hidden = true; },
  };
}

async function fetchShapes(set, onProgress) {
  const [index, buffer] = await Promise.all([
    api.get('robot/meshes', { set }),
    api.binary('robot/meshes.bin', { set }, { onProgress }),
  ]);
  return { index, buffer };
}

async function start() {
  // Everything the first picture needs, requested before any other work: a tunnel's
  // latency is paid once, and the WebGL start-up below overlaps the transfers.
  const meta = Promise.all([api.get('robot'), api.get('robot/joints')]);
  const proxyData = fetchShapes('collision');
  // The shells' download starts at once too: it takes the link's bandwidth for seconds,
  // while the proxies (70 kB) are in after a fraction of one, and the page start-up is
  // CPU time that overlaps it.
  const progress = loadProgress('shell meshes');
  const shellData = fetchShapes('visual', (n, total) => progress.update(n, total));
  shellData.catch(() => {});  // reported below, where it is awaited
  meta.catch(() => {});
  const viewer = new Viewer($('#viewport'));
  onTheme = (t) => { viewer.setTheme(t); window.throwmap?.plots?.draw(); };
  applyTheme();
  say('loading the robot…');
  const [info, { joints }] = await meta;
  $('#robot-name').textContent = `${info.name} · ${info.nq} joints`;
  const robot = new RobotView(info.links.map((l) => l.name));
  viewer.add(robot.group);
  const app = { api, viewer, robot, poses: new Map(), plan: null, sim: null, timings: {} };
  window.throwmap = app;  // for the browser tests and the console
  const proxies = proxyData.then(({ index, buffer }) =>
    robot.setShapes('collision', buildLinkShapes(index, buffer, { color: SET_COLORS.collision })));

  // Joints, with live collision
  let firstPoses;
  const posesIn = new Promise((resolve) => { firstPoses = resolve; });
  const jointPanel = new JointPanel($('#joints-panel .body'), {
    api, joints,
    onPoses: (poses) => {
      app.poses = poses;
      robot.applyPoses(poses);
      app.srm?.placeInBase();
      firstPoses();
      // Before the first picture (camera framed) a frame would be software-rendered for nothing.
      if (app.drawn) viewer.requestRender();
    },
    onCollision: (links) => { robot.setColliding(links); viewer.requestRender(); },
  });
  app.joints = jointPanel;
  jointPanel.setAll({});  // the first FK: poses for the first picture

  // The first picture: the proxies (small) as soon as they and the first FK are in, before
  // the other panels are built (on a busy CPU that takes a while). The shells (about
  // 10 MB, 2.7 MB gzipped) are swapped in when they have arrived.
  await proxies;
  await Promise.race([posesIn, new Promise((r) => setTimeout(r, 15000))]);
  app.drawn = true;
  const b = robot.bounds();
  viewer.setGround(b.min.z);
  frameRobot(null);
  viewer.setPreset('oblique');
  viewer.requestRender();
  await nextFrame();
  app.timings.firstDraw = performance.now();  // ms since navigation
  document.body.dataset.drawn = 'true';

  // View panel
  const view = $('#view-panel .body');
  const display = el('select', { id: 'display', onchange: () => { robot.setDisplay(display.value); viewer.requestRender(); } },
    el('option', { value: 'visual', text: 'shell meshes' }), el('option', { value: 'collision', text: 'collision proxies' }),
    el('option', { value: 'both', text: 'both (shells see-through)' }));
  const toggles = ['robot', 'ground', 'target', 'srm', 'plan', 'simulation', 'sweep'].map((name) => el('label', {},
    el('input', { type: 'checkbox', checked: true, id: `show-${name}`,
      onchange: (e) => (name === 'robot' ? hideRobot(!e.target.checked) : viewer.setVisible(name, e.target.checked)) }), ` ${name}`));
  const shot = el('button', { type: 'button', id: 'screenshot', text: 'Save screenshot',
    onclick: async () => download(await viewer.screenshot(), `throwmap-${new Date().toISOString().replace(/[:.]/g, '-')}.png`) });
  const tree = el('details', { id: 'scene-tree', class: 'scene-tree' }, el('summary', { text: 'links (visibility per link)' }),
    el('div', { class: 'tree-body' }, ...info.links.map((l) => el('label', {},
      el('input', { type: 'checkbox', checked: true, dataset: { link: l.name },
        onchange: (e) => { robot.setLinkVisible(l.name, e.target.checked); viewer.requestRender(); } }), ` ${l.name}`))));
  view.append(
    el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'robot' }), display),
    el('div', { class: 'row presets' }, ...PRESET_NAMES.map((p, i) => el('button', { type: 'button', id: `cam-${p}`, text: p,
      title: `camera: ${p} (${i + 1})`, onclick: () => viewer.setPreset(p) }))),
    el('div', { class: 'row toggles' }, ...toggles),
    el('label', { title: 'a software renderer orbits the proxies about twice as fast as the shells' },
      el('input', { type: 'checkbox', id: 'lod' }), ' proxies while orbiting'),
    tree, shot);
  function hideRobot(hidden) {
    robot.group.visible = !hidden;
    $('#show-robot').checked = !hidden;
    $('#srm-hide-robot').checked = hidden;
    viewer.requestRender();
  }

  // SRM
  const srm = new SrmPanel($('#srm-panel .body'), {
    api, viewer, links: info.links, joints,
    getPose: (name) => app.poses.get(name),
    getConfiguration: () => jointPanel.configuration(),
    onMap: async (meta) => {
      writeHash({ map: meta.id });
      plan.setMaps((await api.get('srm')).maps);
      stored.refresh();
    },
    onHideRobot: (hidden) => hideRobot(hidden),
    // The slab view cuts the robot at the slab's near face: what lies between the camera
    // and the slab (the torso in front of the Fig. 2 slab) is not drawn.
    onSlab: (planes) => {
      if (!planes) robot.setClipping(null);
      else {
        const forward = viewer.camera.getWorldDirection(new THREE.Vector3());
        robot.setClipping([planes.find((p) => p.normal.dot(forward) > 0) ?? planes[0]]);
      }
      viewer.requestRender();
    },
  });
  app.srm = srm;

  // Playback, plan, simulation, plots
  const playback = new PlaybackBar($('#timeline'), { viewer });
  const plots = new PlotsPanel($('#plots-panel'), { onSeek: (t) => playback.seek(t) });
  playback.onTime = (t) => plots.setTime(t);
  app.playback = playback;
  app.plots = plots;

  // Frames the robot and a target; a far target is clamped (camera_fit.js).
  function frameRobot(target) {
    const b = robot.bounds();
    if (b.isEmpty()) return;
    const f = fitBox({ min: b.min.toArray(), max: b.max.toArray() }, target);
    viewer.fit(new THREE.Box3(new THREE.Vector3(...f.min), new THREE.Vector3(...f.max)).expandByScalar(0.25));
  }
  app.frameRobot = frameRobot;

  const plan = new PlanPanel($('#plan-panel .body'), {
    api, viewer, say,
    getConfiguration: () => jointPanel.configuration(),
    onSeek: (t) => { playback.select('plan'); playback.seek(t); },
    onClear: () => {
      app.plan = null;
      playback.removeSource('plan');
      sim.clear();
      writeHash({ plan: null, sim: null });
    },
    onPlan: (p, poses) => {
      app.plan = p;
      sim.clear();
      writeHash({ plan: p.id, sim: null });
      stored.refresh();
      if (!app.keepCamera) {  // a cell clicked on the sweep map keeps the map's view
        frameRobot(p.request?.target);
        viewer.setPreset('oblique');
      }
      if (plan.showMap.checked && p.srm && srm.map?.id !== p.srm) {
        // Drawn only when asked: the cloud hides the path.
        srm.refreshList().then(() => srm.load(p.srm)).catch(() => {});
      }
      if (poses?.frames?.length) {
        playback.addSource('plan', 'plan (commanded)', poses.frames.map((f) => f.t), poses.frames.map((f) => f.phase),
          (i) => robot.applyPoses(plan.framePoses(i)));
      } else {
        playback.removeSource('plan');
      }
    },
  });
  app.planPanel = plan;
  api.get('srm').then(({ maps }) => plan.setMaps(maps)).catch(() => {});

  const sim = new SimPanel($('#sim-panel .body'), {
    api, viewer, say,
    getPlan: () => app.plan,
    onClear: () => {
      app.sim = null;
      playback.removeSource('simulation');
      plots.clear();
      $('#plots-panel').open = false;
      writeHash({ sim: null });
    },
    onResult: (s, poses, series) => {
      app.sim = s;
      writeHash({ sim: s.id });
      stored.refresh();
      if (poses?.frames?.length) {
        playback.addSource('simulation', 'simulation (measured)', poses.frames.map((f) => f.t), poses.frames.map((f) => f.phase),
          (i) => robot.applyPoses(sim.framePoses(i)));
      }
      if (series?.joints?.length) {
        const feas = new Map((app.plan?.feasibility ?? []).map((f) => [f.joint, f]));
        const byName = new Map(joints.map((j) => [j.name, j]));
        plots.setData(series, s.result?.torque_events, (name) => [feas.get(name), byName.get(name)]);
        $('#plots-panel').open = true;
      }
    },
  });
  app.simPanel = sim;

  // Sweeps: the map on the floor; a clicked cell's plan (and its simulation) in the panels above.
  const sweep = new SweepPanel($('#sweep-panel .body'), {
    api, viewer, say,
    getPlanRequest: () => plan.form.value(),
    getSrm: () => plan.srmSel.value,
    onSweep: (job) => writeHash({ sweep: job.id }),
    onCellPlan: async (p, row, simulate) => {
      app.keepCamera = true;
      try {
        await plan.show(p);
      } finally {
        app.keepCamera = false;
      }
      if (simulate) await sim.run();
    },
    // The robot and the whole map in view.
    onDrawn: (cells) => {
      const box = robot.bounds().clone();
      for (const c of cells) box.expandByPoint(new THREE.Vector3(...c.center));
      if (box.isEmpty()) return;
      viewer.fit(box.expandByScalar(0.25));
      viewer.setPreset('oblique');
    },
  });
  app.sweep = sweep;

  const stored = new StoredPanel($('#stored-panel .body'), {
    api,
    onShow: (kind, id) => show(kind, id).catch((e) => say(describeError(e), 'error')),
    onDeleted: (kind, id) => {
      if (kind === 'maps') { srm.refreshList(); api.get('srm').then(({ maps }) => plan.setMaps(maps)).catch(() => {}); }
      if (kind === 'plans' && app.plan?.id === id) plan.clear();
      if (kind === 'simulations' && app.sim?.id === id) sim.clear();
    },
  });
  app.stored = stored;
  $('#stored-panel').addEventListener('toggle', () => { if ($('#stored-panel').open) stored.refresh(); });

  async function show(kind, id) {
    if (kind === 'maps') return srm.load(id);
    if (kind === 'plans') return plan.show(await api.get(`plans/${encodeURIComponent(id)}`));
    if (kind === 'simulations') {
      const s = await api.get(`simulations/${encodeURIComponent(id)}`);
      const pid = s.params?.plan ?? s.result?.plan;
      if (pid && app.plan?.id !== pid) await plan.show(await api.get(`plans/${encodeURIComponent(pid)}`));
      return sim.show(s);
    }
    return undefined;
  }

  // URL hash: what is shown, restored on reload.
  let restoring = true;
  const hashState = {};
  function writeHash(change) {
    Object.assign(hashState, change);
    if (restoring) return;
    const h = formatHashState({ ...hashState, cam: viewer.cameraState() }, location.hash);
    if (h !== location.hash) history.replaceState(null, '', h || location.pathname + location.search);
  }
  // Proxies while orbiting (when asked), the shells again when the camera stops.
  viewer.onCameraStart = () => { if ($('#lod').checked) robot.setLod(true); };
  viewer.onCameraEnd = () => {
    if (robot.lod) { robot.setLod(false); viewer.requestRender(); }
    writeHash({});
  };

  say('robot drawn (collision proxies); loading the shell meshes…');
  try {
    const { index, buffer } = await shellData;
    robot.setShapes('visual', buildLinkShapes(index, buffer, { color: SET_COLORS.visual }));
  } catch (e) {
    say(`shell meshes: ${describeError(e)} (showing the proxies)`, 'error');
  } finally {
    progress.done();
  }
  viewer.requestRender();
  app.timings.shells = performance.now();

  // Restore what the address names (a reload, a shared link).
  const want = parseHashState(location.hash);
  try {
    if (want.map) await srm.load(want.map);
    if (want.plan) await show('plans', want.plan);
    if (want.sim) await sim.show(await api.get(`simulations/${encodeURIComponent(want.sim)}`));
    if (want.sweep) await sweep.load(want.sweep);
  } catch (e) {
    say(`could not restore from the address: ${describeError(e)}`, 'error');
  }
  if (want.cam) viewer.setCameraState(want.cam);
  restoring = false;
  writeHash({});
  installShortcuts({ viewer, playback, frameRobot: () => { frameRobot(app.plan?.request?.target ?? null); viewer.reframe(); } });
  await nextFrame();
  app.timings.ready = performance.now();
  document.body.dataset.ready = 'true';
  if (!/^(plan|simulation|could not)/.test(statusBar.textContent) && statusBar.dataset.kind !== 'error') say('ready');
}

function installShortcuts({ viewer, playback, frameRobot }) {
  window.addEventListener('keydown', (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    const t = e.target;
    if (t instanceof HTMLElement && (t.isContentEditable || ['INPUT', 'SELECT', 'TEXTAREA', 'BUTTON'].includes(t.tagName)) &&
      !(t.tagName === 'INPUT' && t.type === 'range' && t.id === 'scrub')) return;
    const presets = { 1: 'front', 2: 'side', 3: 'top', 4: 'oblique' };
    if (e.key === ' ') playback.toggle();
    else if (e.key === 'ArrowLeft') playback.step(-1);
    else if (e.key === 'ArrowRight') playback.step(1);
    else if (presets[e.key]) viewer.setPreset(presets[e.key]);
    else if (e.key === 'f' || e.key === 'F') frameRobot();
    else if (e.key === '[') toggleSidebar();
    else if (e.key === 't' || e.key === 'T') cycleTheme();
    else if (e.key === '?') toggleHelp();
    else return;
    e.preventDefault();
  });
}

const nextFrame = () => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));

start().catch((e) => {
  say(`could not start: ${describeError(e)}`, 'error');
  document.body.dataset.ready = 'error';
});
