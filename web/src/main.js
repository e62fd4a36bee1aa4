// Wires the panels together. The page is a thin viewer: every pose, collision, map, plan
// and simulation comes from the server; this file only routes data between modules.
import * as THREE from 'three';
import './style.css';
import { Api } from './api.js';
import { $, download, el } from './dom.js';
import { describeError } from './errors.js';
import { JointPanel } from './joints.js';
import { PlanPanel } from './plan.js';
import { PlaybackBar } from './playback.js';
import { PlotsPanel } from './plots.js';
import { buildLinkShapes, RobotView, SET_COLORS } from './robot.js';
import { SimPanel } from './sim.js';
import { SrmPanel } from './srm.js';
import { PRESET_NAMES, Viewer } from './viewer.js';

const api = new Api();
const statusBar = $('#status');
const say = (text, kind = 'info') => {
  statusBar.textContent = text;
  statusBar.dataset.kind = kind;
};
window.addEventListener('unhandledrejection', (e) => say(describeError(e.reason), 'error'));

function tokenBox() {
  const input = el('input', { type: 'password', id: 'token', placeholder: 'bearer token', autocomplete: 'off' });
  const box = el('form', { class: 'token-box', onsubmit: (e) => { e.preventDefault(); api.setToken(input.value); location.reload(); } },
    el('label', {}, 'this server needs a token: ', input), el('button', { type: 'submit', text: 'use' }));
  $('header').append(box);
}
api.onUnauthorized = () => { if (!$('.token-box')) tokenBox(); };

async function loadShapes(robot, set) {
  const index = await api.get('robot/meshes', { set });
  const buffer = await api.binary('robot/meshes.bin', { set });
  robot.setShapes(set, buildLinkShapes(index, buffer, { color: SET_COLORS[set] }));
}

async function start() {
  const viewer = new Viewer($('#viewport'));
  say('loading the robot…');
  const [info, { joints }] = await Promise.all([api.get('robot'), api.get('robot/joints')]);
  $('#robot-name').textContent = `${info.name} · ${info.nq} joints`;
  const robot = new RobotView(info.links.map((l) => l.name));
  viewer.add(robot.group);
  const app = { api, viewer, robot, poses: new Map(), plan: null, sim: null };
  window.throwmap = app;  // for the browser tests and the console

  // View panel
  const view = $('#view-panel .body');
  const display = el('select', { id: 'display', onchange: () => { robot.setDisplay(display.value); viewer.requestRender(); } },
    el('option', { value: 'visual', text: 'shell meshes' }), el('option', { value: 'collision', text: 'collision proxies' }),
    el('option', { value: 'both', text: 'both (shells see-through)' }));
  const toggles = ['ground', 'target', 'srm', 'plan', 'simulation'].map((name) => el('label', {},
    el('input', { type: 'checkbox', checked: true, id: `show-${name}`, onchange: (e) => viewer.setVisible(name, e.target.checked) }), ` ${name}`));
  const shot = el('button', { type: 'button', id: 'screenshot', text: 'Save screenshot',
    onclick: async () => download(await viewer.screenshot(), `throwmap-${new Date().toISOString().replace(/[:.]/g, '-')}.png`) });
  view.append(
    el('label', { class: 'field' }, el('span', { class: 'field-label', text: 'robot' }), display),
    el('div', { class: 'row presets' }, ...PRESET_NAMES.map((p) => el('button', { type: 'button', id: `cam-${p}`, text: p, onclick: () => viewer.setPreset(p) }))),
    el('div', { class: 'row toggles' }, ...toggles), shot);

  // Joints, with live collision
  const jointPanel = new JointPanel($('#joints-panel .body'), {
    api, joints,
    onPoses: (poses) => {
      app.poses = poses;
      robot.applyPoses(poses);
      srm?.placeInBase();
      viewer.requestRender();
    },
    onCollision: (links) => { robot.setColliding(links); viewer.requestRender(); },
  });
  app.joints = jointPanel;

  // SRM
  const srm = new SrmPanel($('#srm-panel .body'), {
    api, viewer, links: info.links, joints,
    getPose: (name) => app.poses.get(name),
    getConfiguration: () => jointPanel.configuration(),
    onMap: async () => plan.setMaps((await api.get('srm')).maps),
  });
  app.srm = srm;

  // Playback, plan, simulation, plots
  const playback = new PlaybackBar($('#timeline'), { viewer });
  const plots = new PlotsPanel($('#plots-panel'));
  playback.onTime = (t) => plots.setTime(t);
  app.playback = playback;
  app.plots = plots;

  const plan = new PlanPanel($('#plan-panel .body'), {
    api, viewer,
    getConfiguration: () => jointPanel.configuration(),
    onPlan: (p, poses) => {
      app.plan = p;
      if (p.request?.target) {  // the robot and the target in view
        const box = robot.bounds().expandByPoint(new THREE.Vector3(...p.request.target));
        viewer.fit(box);
        viewer.setPreset('oblique');
      }
      if (p.srm && srm.map?.id !== p.srm) {
        // Draw the plan over the map it was placed in (the server's default map too).
        srm.refreshList().then(() => srm.load(p.srm)).catch(() => {});
      }
      if (poses?.frames?.length) {
        playback.addSource('plan', 'plan (commanded)', poses.frames.map((f) => f.t), poses.frames.map((f) => f.phase),
          (i) => robot.applyPoses(plan.framePoses(i)));
      }
    },
  });
  app.planPanel = plan;
  api.get('srm').then(({ maps }) => plan.setMaps(maps)).catch(() => {});

  const sim = new SimPanel($('#sim-panel .body'), {
    api, viewer,
    getPlan: () => app.plan,
    onResult: (s, poses, series) => {
      app.sim = s;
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

  // Geometry: proxies first (small), shells after (about 10 MB).
  await loadShapes(robot, 'collision');
  jointPanel.setAll({});
  const shells = loadShapes(robot, 'visual').catch((e) => say(`shell meshes: ${describeError(e)}`, 'error'));
  await waitFor(() => jointPanel.updates > 0, 15000);
  const b = robot.bounds();
  viewer.setGround(b.min.z);
  viewer.fit(b.clone().expandByScalar(0.25));
  viewer.setPreset('oblique');
  await shells;
  viewer.requestRender();
  document.body.dataset.ready = 'true';
  say('ready');
}

function waitFor(cond, ms) {
  return new Promise((resolve) => {
    const t0 = performance.now();
    const check = () => (cond() || performance.now() - t0 > ms ? resolve() : setTimeout(check, 50));
    check();
  });
}

start().catch((e) => {
  say(`could not start: ${describeError(e)}`, 'error');
  document.body.dataset.ready = 'error';
});
