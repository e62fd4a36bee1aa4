// The API calls of the web page (web/src), written against the client that openapi-typescript
// generates from server/openapi.json: `tsc --noEmit` fails when the spec and the page disagree
// on a path, a method, a query parameter, a request body field or a response field the page
// reads. check.mjs fails when the page makes a call this file does not list.
import type { paths } from './generated/api';

type Method = 'get' | 'post' | 'delete';
type Op<P extends keyof paths, M extends Method> = NonNullable<paths[P][M]>;
type PathsWith<M extends Method> = { [P in keyof paths]: [NonNullable<paths[P][M]>] extends [never] ? never : P }[keyof paths];
type Query<O> = O extends { parameters: { query?: infer Q } } ? ([NonNullable<Q>] extends [never] ? Record<string, never> : NonNullable<Q>) : never;
// A POST without a declared body: the page sends {} (a JSON body, as the server requires).
type Body<O> = O extends { requestBody: { content: { 'application/json': infer B } } }
  ? B
  : O extends { requestBody?: { content: { 'application/json': infer B } } }
    ? B
    : Record<string, never>;
type Json<O> = O extends { responses: infer R }
  ? { [C in keyof R]: C extends 200 | 201 | 202 ? (R[C] extends { content: { 'application/json': infer J } } ? J : never) : never }[keyof R]
  : never;

declare function get<P extends PathsWith<'get'>>(path: P, query?: Query<Op<P, 'get'>>): Promise<Json<Op<P, 'get'>>>;
declare function post<P extends PathsWith<'post'>>(path: P, body: Body<Op<P, 'post'>>): Promise<Json<Op<P, 'post'>>>;
declare function del<P extends PathsWith<'delete'>>(path: P): Promise<void>;
declare const id: string;
declare const q: Record<string, number>;

export async function page(): Promise<void> {
  // main.js
  const index = await get('/api/robot/meshes', { set: 'visual' });
  const bufferUrl: string = index.buffer_url;
  await get('/api/robot/meshes.bin', { set: 'collision' });
  const info = await get('/api/robot');
  const rootLink: string = info.root_link;
  const { joints } = await get('/api/robot/joints');
  const firstJoint: string | undefined = joints[0]?.name;

  // joints.js: live FK and self-collision of the slider pose
  const fk = await post('/api/robot/fk', { q });
  await post('/api/robot/collision', { q, mode: 'proxy' });

  // srm.js: build a map, follow the job, load and download its points
  const { maps } = await get('/api/srm');
  const done = maps.filter((m) => m.state === 'done').map((m) => [m.id, m.params] as const);
  const job = await post('/api/srm', {
    chain_base: 'Torso',
    chain_tip: 'rightHandGrasp',
    samples: 100000,
    seed: 1,
    mode: 'proxy',
    active_joints: ['RSP', 'RSR'],
    static_values: { LSP: 0.1 },
  });
  const jobId: string = job.id;
  await post('/api/jobs/{id}/cancel', {});
  const map = await get('/api/srm/{id}');
  const mapState: 'queued' | 'running' | 'done' | 'failed' | 'cancelled' | 'interrupted' = map.state;
  await get('/api/srm/{id}/points');
  await get('/api/srm/{id}/points.ply', { color: 'manipulability' });
  await get('/api/srm/{id}/points.csv');
  await get('/api/srm/{id}/slice', { axis: 'y', min: -0.22, max: -0.21 });

  // api.js waitForJob: poll until the job ends
  const polled = await get('/api/jobs/{id}');
  const progress: number = polled.progress;
  const eta: number | null = polled.eta_s;
  const error: string | null = polled.error;

  // plan.js: presets, plan, playback poses, downloads
  await get('/api/presets/plan');
  const plan = await post('/api/plans', {
    preset: 'paper',
    srm: id,
    request: {
      target: [3, 0, -1.046],
      release_point: null,
      launch: 'pitch',
      pitch_deg: 45,
      t_e: 0.1,
      T_r: 0.01,
      d: 0.05,
      style: 'underhand',
      entry: 'step',
      ik: { method: 'jt', gain: 0, damping: 0.05, max_iterations: 200, tolerance: 1e-4 },
      seed: 1,
      solutions: 1,
      max_candidates: 50,
      retarget: true,
      velocity_scale: 1,
      acceleration_scale: 1,
      q_initial: q,
    },
  });
  const planStatus: 'ok' | 'release_impossible' | 'no_candidate' | undefined = plan.status;
  await get('/api/plans/{id}/poses', { every: 1 });
  await get('/api/plans/{id}');
  await get('/api/plans/{id}/trajectory.csv');

  // sim.js: run a simulation, follow its job, fetch poses and series, downloads
  const sim = await post('/api/simulations', {
    plan: id,
    wait_ms: 1500,
    options: { dt: 0.001, interpolation: 'linear', bandwidth_hz: 20, damping_ratio: 1, feedforward: 'none', ideal: false, drag_coefficient: 0 },
  });
  await get('/api/simulations/{id}');
  await get('/api/simulations/{id}/poses', { every: 10 });
  await get('/api/simulations/{id}/series', { every: 5 });
  await get('/api/simulations/{id}/result.json');
  await get('/api/simulations/{id}/series.csv');

  // sweep.js: run a sweep, follow its job, draw its rows, re-plan a clicked cell, download the CSV
  const sweep = await post('/api/sweeps', {
    x: [1.5, 2, 2],
    y: [-0.2, 0.2, 2],
    request: { max_candidates: 50 },
    srm: id,
    monte_carlo: 0,
    seed: 1,
    radius: 0.1,
    simulate: true,
  });
  const sweepId: string = sweep.id;
  const { sweeps } = await get('/api/sweeps');
  const listed = sweeps.map((s) => [s.id, s.state, s.params] as const);
  const shown = await get('/api/sweeps/{id}');
  const sweepState: string = shown.state;
  const { rows } = await get('/api/sweeps/{id}/results');
  const cell = rows.map((r) => [r.index, r.x, r.y, r.z, r.status, r.executable, r.margin, r.limit_ratio, r.worst_joint, r.release_speed,
    r.pitch_deg, r.sim_status, r.sim_landing_error, r.mc_runs, r.mc_landed, r.mc_p90_error, r.mc_within, r.why] as const);
  await get('/api/sweeps/{id}/results.csv');
  const cellPlan = await post('/api/sweeps/{id}/cells/{index}/plan', {});
  const cellPlanId: string | undefined = cellPlan.id;

  void [bufferUrl, rootLink, firstJoint, fk, done, jobId, mapState, progress, eta, error, planStatus, sim, del,
    sweepId, listed, sweepState, cell, cellPlanId];

  // stored.js: the lists of stored maps, plans and simulations, with delete
  await get('/api/plans');
  await get('/api/simulations');
  await del('/api/srm/{id}');
  await del('/api/plans/{id}');
  await del('/api/simulations/{id}');
}
