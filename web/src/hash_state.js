// What the page shows, kept in the address's #hash so a reload (or a shared link) brings
// it back: #map=ID&plan=ID&sim=ID&sweep=ID&cam=px,py,pz,tx,ty,tz (camera position and target, m).
// Other keys in the hash (token=...) are kept as they are.

const ID = /^[A-Za-z0-9_-]{1,64}$/;
const KEYS = ['map', 'plan', 'sim', 'sweep', 'cam'];
const IDS = ['map', 'plan', 'sim', 'sweep'];

// "#map=a&cam=1,2,3,0,0,0" -> {map: 'a', cam: [1, 2, 3, 0, 0, 0]}; bad values are dropped.
export function parseHashState(hash) {
  const params = new URLSearchParams(String(hash ?? '').replace(/^#/, ''));
  const out = {};
  for (const k of IDS) {
    const v = params.get(k);
    if (v && ID.test(v)) out[k] = v;
  }
  const cam = params.get('cam');
  if (cam) {
    const v = cam.split(',').map(Number);
    if (v.length === 6 && v.every(Number.isFinite)) out.cam = v;
  }
  return out;
}

// The hash for `state`, keeping the keys of `previous` this module does not own.
export function formatHashState(state, previous = '') {
  const old = new URLSearchParams(String(previous ?? '').replace(/^#/, ''));
  const params = new URLSearchParams();
  for (const [k, v] of old) if (!KEYS.includes(k)) params.append(k, v);
  for (const k of IDS) if (state[k] && ID.test(state[k])) params.set(k, state[k]);
  if (Array.isArray(state.cam) && state.cam.length === 6 && state.cam.every(Number.isFinite))
    params.set('cam', state.cam.map((x) => String(+x.toFixed(4))).join(','));
  const s = params.toString().replace(/%2C/g, ',');
  return s ? `#${s}` : '';
}
