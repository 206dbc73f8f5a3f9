// The 3D replay of a Boogie run (`boogie view DIR`). Every point comes computed from the server's
// /replay.json (tools/boogie/replay.hpp: common/'s kinematics); this page holds no geometry of
// the robot, only how to draw it. World frame: the plant's, z up, metres.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const kBackground = 0x1b2230;
const kTrunkColour = 0xc8ced8;
const kJointColour = 0x5a6270;
const kContactColour = 0x20ff50;
const kFreeFootColour = 0x404652;
const kTrailColour = 0xffd23c;
// The commanded path (where the host's command would have taken the CG) and a mission's waypoints.
const kCommandedColour = 0x38c8ff;
// The terrain (when not flat): low ground dark, high ground light, as a relief shaded by the sun.
const kTerrainLow = new THREE.Color(0x3a4356);
const kTerrainHigh = new THREE.Color(0x8a93a8);
// Feet drawn larger than their 8 mm sphere so that they show past the 10 mm tibia.
const kFootDrawScale = 1.6;

// |τ| / limit → colour: blue (idle), light grey (half), red (at the limit). Green stays for contact.
const kCold = new THREE.Color(0x3050ff);
const kMid = new THREE.Color(0xd9d9d9);
const kHot = new THREE.Color(0xff2619);
function torqueColour(fraction, out) {
  const f = Math.min(Math.max(fraction, 0), 1);
  return f < 0.5 ? out.lerpColors(kCold, kMid, f / 0.5) : out.lerpColors(kMid, kHot, (f - 0.5) / 0.5);
}

const hook = { ready: false, error: null, frameCount: 0 };
window.boogie = hook;

function fail(message) {
  hook.error = message;
  const box = document.getElementById('message');
  box.textContent = message;
  box.hidden = false;
}

const v3 = (a) => new THREE.Vector3(a[0], a[1], a[2]);

/// A cylinder from a to b: a unit cylinder (radius 1, height 1, along y) scaled and turned.
const kUp = new THREE.Vector3(0, 1, 0);
function placeLink(mesh, a, b, radius) {
  const d = new THREE.Vector3().subVectors(b, a);
  const length = d.length();
  mesh.position.addVectors(a, b).multiplyScalar(0.5);
  mesh.scale.set(radius, Math.max(length, 1e-6), radius);
  if (length > 1e-9) mesh.quaternion.setFromUnitVectors(kUp, d.divideScalar(length));
}

function buildTrunk(geometry) {
  const shape = new THREE.Shape(geometry.trunk_vertices_m.map((p) => new THREE.Vector2(p[0], p[1])));
  const h = geometry.trunk_height_m;
  const prism = new THREE.ExtrudeGeometry(shape, { depth: h, bevelEnabled: false });
  prism.translate(0, 0, -h / 2);  // the body frame's origin is the trunk's centre
  const trunk = new THREE.Group();
  trunk.add(new THREE.Mesh(prism, new THREE.MeshLambertMaterial({ color: kTrunkColour })));
  // Body-forward (+x): a dark arrow on the top face, towards the front edge.
  const r = Math.hypot(geometry.trunk_vertices_m[0][0], geometry.trunk_vertices_m[0][1]);
  const arrow = new THREE.Shape([new THREE.Vector2(0.85 * r, 0), new THREE.Vector2(0.55 * r, 0.12 * r),
    new THREE.Vector2(0.55 * r, -0.12 * r)]);
  const arrowMesh = new THREE.Mesh(new THREE.ShapeGeometry(arrow), new THREE.MeshBasicMaterial({ color: 0x2a3140 }));
  arrowMesh.position.z = h / 2 + 1e-4;
  trunk.add(arrowMesh);
  return trunk;
}

// The terrain's samples (row by row, x fastest) as a triangle mesh, coloured by height.
function buildTerrain(t) {
  const { nx, ny, step_m: step, z_m: z } = t;
  const [x0, y0] = t.origin_m;
  const positions = new Float32Array(nx * ny * 3);
  const colours = new Float32Array(nx * ny * 3);
  let lo = Infinity;
  let hi = -Infinity;
  for (const h of z) {
    lo = Math.min(lo, h);
    hi = Math.max(hi, h);
  }
  const colour = new THREE.Color();
  for (let j = 0; j < ny; ++j) {
    for (let i = 0; i < nx; ++i) {
      const k = j * nx + i;
      positions.set([x0 + i * step, y0 + j * step, z[k]], 3 * k);
      colour.lerpColors(kTerrainLow, kTerrainHigh, hi > lo ? (z[k] - lo) / (hi - lo) : 0.5);
      colours.set([colour.r, colour.g, colour.b], 3 * k);
    }
  }
  const index = [];
  for (let j = 0; j + 1 < ny; ++j) {
    for (let i = 0; i + 1 < nx; ++i) {
      const a = j * nx + i;
      index.push(a, a + 1, a + nx + 1, a, a + nx + 1, a + nx);
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
  geometry.setIndex(index);
  geometry.computeVertexNormals();
  const mesh = new THREE.Mesh(geometry, new THREE.MeshLambertMaterial({ vertexColors: true }));
  mesh.name = 'terrain';
  return mesh;
}

async function main() {
  const response = await fetch('replay.json');
  if (!response.ok) throw new Error(`replay.json: HTTP ${response.status}`);
  const replay = await response.json();
  const frames = replay.frames;
  if (!frames || frames.length === 0) throw new Error('the run has no frames');
  const geometry = replay.geometry;

  const canvas = document.getElementById('scene');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setClearColor(kBackground);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 50);
  camera.up.set(0, 0, 1);
  const start = v3(frames[0].position_m);
  camera.position.set(start.x + 0.55, start.y - 0.8, start.z + 0.45);
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(start);
  controls.update();

  scene.add(new THREE.HemisphereLight(0xffffff, 0x303848, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(0.4, -0.6, 1.0);
  scene.add(sun);

  // The ground: the run's terrain as a mesh on its samples, or (flat) a grid in the xy plane,
  // 10 cm cells, centred on the start.
  const terrain = replay.terrain;
  if (terrain) {
    scene.add(buildTerrain(terrain));
    hook.terrain = terrain.spec;
  } else {
    const grid = new THREE.GridHelper(3, 30, 0x56607a, 0x343c4e);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(start.x, start.y, 0);
    scene.add(grid);
    hook.terrain = 'flat';
  }
  document.getElementById('terrain').textContent = `ground: ${hook.terrain}`;

  const trunk = buildTrunk(geometry);
  scene.add(trunk);

  const segmentRadius = geometry.segment_radius_m;
  const unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 16);
  const ball = new THREE.SphereGeometry(1, 20, 12);
  const jointMaterial = new THREE.MeshLambertMaterial({ color: kJointColour });
  const legs = [];
  for (let leg = 0; leg < 6; ++leg) {
    const links = [];
    for (let j = 0; j < 3; ++j) {
      const link = new THREE.Mesh(unitCylinder, new THREE.MeshLambertMaterial({ color: kCold }));
      scene.add(link);
      links.push(link);
    }
    const joints = [];
    for (let j = 0; j < 3; ++j) {
      const joint = new THREE.Mesh(ball, jointMaterial);
      joint.scale.setScalar(1.15 * segmentRadius);
      scene.add(joint);
      joints.push(joint);
    }
    const foot = new THREE.Mesh(ball, new THREE.MeshLambertMaterial({ color: kFreeFootColour }));
    foot.scale.setScalar(kFootDrawScale * geometry.foot_radius_m);
    scene.add(foot);
    legs.push({ links, joints, foot });
  }

  // The CG trail: every frame's point, drawn up to the current one.
  const trailPoints = new Float32Array(frames.length * 3);
  frames.forEach((f, i) => trailPoints.set(f.position_m, 3 * i));
  const trailGeometry = new THREE.BufferGeometry();
  trailGeometry.setAttribute('position', new THREE.BufferAttribute(trailPoints, 3));
  const trail = new THREE.Line(trailGeometry, new THREE.LineBasicMaterial({ color: kTrailColour }));
  trail.frustumCulled = false;
  scene.add(trail);

  // A commanded walk: the commanded path, drawn whole (the plan), and the waypoints as rings.
  const commanded = replay.commanded_m || [];
  if (commanded.length === frames.length) {
    const points = new Float32Array(commanded.length * 3);
    commanded.forEach((p, i) => points.set(p, 3 * i));
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(points, 3));
    const line = new THREE.Line(geometry, new THREE.LineDashedMaterial({ color: kCommandedColour, dashSize: 0.03, gapSize: 0.015 }));
    line.computeLineDistances();
    line.frustumCulled = false;
    scene.add(line);
  }
  const waypoints = replay.waypoints_m || [];
  for (const w of waypoints) {
    const ring = new THREE.Mesh(new THREE.RingGeometry(0.05, 0.07, 32), new THREE.MeshBasicMaterial({ color: kCommandedColour, side: THREE.DoubleSide }));
    ring.position.set(w[0], w[1], 0.002);  // on the ground, under the point
    scene.add(ring);
  }
  hook.commandedPoints = commanded.length === frames.length ? commanded.length : 0;
  document.getElementById('legend-commanded').hidden = hook.commandedPoints === 0 && waypoints.length === 0;
  hook.waypoints = waypoints.length;
  hook.commandedColour = kCommandedColour.toString(16).padStart(6, '0');

  const scrub = document.getElementById('scrub');
  const playButton = document.getElementById('play');
  const speedSelect = document.getElementById('speed');
  const timeOut = document.getElementById('time');
  const follow = document.getElementById('follow');
  const t0 = frames[0].t_s;
  const t1 = frames[frames.length - 1].t_s;
  scrub.min = String(t0);
  scrub.max = String(t1);
  document.getElementById('legend-mid').textContent = String(geometry.torque_limit_Nm / 2);
  document.getElementById('legend-max').textContent = `${geometry.torque_limit_Nm} N·m`;

  let time = t0;
  let index = 0;
  let playing = true;
  const focus = start.clone();

  /// The last frame at or before t.
  function frameAt(t) {
    let lo = 0;
    let hi = frames.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (frames[mid].t_s <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  const colour = new THREE.Color();
  function show(i) {
    index = i;
    const f = frames[i];
    trunk.position.set(...f.position_m);
    trunk.quaternion.set(...f.quaternion_xyzw);
    f.legs.forEach((l, leg) => {
      const points = [v3(l.hip_m), v3(l.knee_m), v3(l.ankle_m), v3(l.foot_m)];
      const drawn = legs[leg];
      for (let j = 0; j < 3; ++j) {
        placeLink(drawn.links[j], points[j], points[j + 1], segmentRadius);
        drawn.links[j].material.color.copy(torqueColour(l.torque_fraction[j], colour));
        drawn.joints[j].position.copy(points[j]);
      }
      drawn.foot.position.copy(points[3]);
      drawn.foot.material.color.set(l.contact ? kContactColour : kFreeFootColour);
    });
    trailGeometry.setDrawRange(0, i + 1);
    if (follow.checked) {
      // The camera keeps its offset to the trunk in the ground plane.
      const d = new THREE.Vector3(f.position_m[0] - focus.x, f.position_m[1] - focus.y, 0);
      focus.add(d);
      camera.position.add(d);
      controls.target.add(d);
      controls.update();
    }
  }

  function resize() {
    const w = canvas.clientWidth;
    const h = canvas.clientHeight;
    if (canvas.width !== Math.floor(w * window.devicePixelRatio) || canvas.height !== Math.floor(h * window.devicePixelRatio)) {
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(h, 1);
      camera.updateProjectionMatrix();
    }
  }

  function render() {
    resize();
    renderer.render(scene, camera);
  }

  function setTime(t) {
    time = Math.min(Math.max(t, t0), t1);
    show(frameAt(time));
    scrub.value = String(time);
    timeOut.textContent = `t = ${time.toFixed(3)} s / ${t1.toFixed(3)} s`;
    render();
  }

  function setPlaying(on) {
    playing = on;
    playButton.textContent = on ? 'Pause' : 'Play';
  }

  playButton.addEventListener('click', () => setPlaying(!playing));
  scrub.addEventListener('input', () => setTime(Number(scrub.value)));
  follow.addEventListener('change', () => setTime(time));
  controls.addEventListener('change', () => render());
  window.addEventListener('resize', () => render());

  let last = null;
  function tick(now) {
    if (playing && last !== null) {
      let t = time + ((now - last) / 1000) * Number(speedSelect.value);
      if (t > t1) t = t0;  // loop
      setTime(t);
    }
    last = now;
    requestAnimationFrame(tick);
  }

  Object.assign(hook, {
    frameCount: frames.length,
    duration_s: t1,
    background: new THREE.Color(kBackground).getHexString(),
    trunkColour: new THREE.Color(kTrunkColour).getHexString(),
    time: () => time,
    playing: () => playing,
    setTime,
    setPlaying,
    /// The frame shown: its time, the trunk's centre and the feet (world, m), the contacts.
    pose: () => {
      const f = frames[index];
      return { t_s: f.t_s, frame: index, trunk_m: f.position_m, feet_m: f.legs.map((l) => l.foot_m),
        contact: f.legs.map((l) => l.contact) };
    },
    /// A world point's place on the page [CSS px], and whether it is in front of the camera.
    project: (x, y, z) => {
      const p = new THREE.Vector3(x, y, z).project(camera);
      const box = canvas.getBoundingClientRect();
      return { x: box.left + (p.x + 1) / 2 * box.width, y: box.top + (1 - p.y) / 2 * box.height, visible: p.z > -1 && p.z < 1 };
    },
  });

  setTime(t0);
  hook.ready = true;
  requestAnimationFrame(tick);
}

main().catch((e) => fail(`cannot show the replay: ${e.message}`));
