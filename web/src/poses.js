// Link poses as the server sends them, normalized to {p: [x, y, z], q: [w, x, y, z]}.
// The page never computes kinematics: every pose comes from the server.

// POST api/robot/fk -> Map(link name -> pose).
export function posesFromFk(fk) {
  const out = new Map();
  for (const l of fk?.links ?? []) {
    if (!Array.isArray(l.xyz) || !Array.isArray(l.quat_wxyz)) throw new Error(`link '${l.name}' has no pose`);
    out.set(l.name, { p: l.xyz.map(Number), q: l.quat_wxyz.map(Number) });
  }
  return out;
}

// One frame of GET api/plans/{id}/poses (or simulations): names + [[x,y,z,qw,qx,qy,qz]].
export function posesFromFrame(links, framePoses) {
  if (!Array.isArray(links) || !Array.isArray(framePoses) || links.length !== framePoses.length)
    throw new Error(`a frame has ${framePoses?.length} poses for ${links?.length} links`);
  const out = new Map();
  for (let i = 0; i < links.length; ++i) {
    const v = framePoses[i];
    if (!Array.isArray(v) || v.length !== 7) throw new Error(`pose of '${links[i]}' is not [x,y,z,qw,qx,qy,qz]`);
    out.set(links[i], { p: [v[0], v[1], v[2]], q: [v[3], v[4], v[5], v[6]] });
  }
  return out;
}

// Lowest z over a set of poses (the robot's feet), or null.
export function lowestZ(poses) {
  let z = Infinity;
  for (const { p } of poses.values()) z = Math.min(z, p[2]);
  return Number.isFinite(z) ? z : null;
}

// Links named in the contacts of POST api/robot/collision: {links: Set, pairs: [[a, b, depth]]}.
export function collidingLinks(collision) {
  const links = new Set();
  const pairs = [];
  for (const c of collision?.contacts ?? []) {
    links.add(c.link_a);
    links.add(c.link_b);
    pairs.push([c.link_a, c.link_b, c.depth]);
  }
  pairs.sort((a, b) => b[2] - a[2]);
  return { links, pairs };
}
