// imp viewer page: connects to imp-viewer over the Foxglove WebSocket protocol
// (foxglove.websocket.v1), subscribes to imp/viewer/scene, imp/viewer/arm and
// imp/viewer/partner (JSON) and draws the arm, its partner and the spring with three.js. World frame z up, metres. ?test=1: fixed camera, the view pauses after
// ?frames=N states and publishes what it drew in window.__impTest (the screenshot test).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const params = new URLSearchParams(location.search);
const testMode = params.get('test') === '1';
const testFrames = Math.max(1, Number(params.get('frames') || 30));
const wsUrl = params.get('ws') || `ws://${location.host}/`;

export const LINK_COLOR = 0xe07020;
const JOINT_COLOR = 0x2050c0;
const PATH_COLOR = 0x20a040;
const TRACE_COLOR = 0x9030c0;
export const PARTNER_COLOR = 0xc0183c;  // unlit, so that the screenshot test finds it exactly
const SPRING_COLOR = 0x303030;
const STRIP_COLORS = ['#d03030', '#2070d0', '#20a040', '#a040c0', '#c08000', '#00a0a0'];
const TRACE_POINTS = 2000;
const STRIP_SECONDS = 10;

// ---- three.js scene ----
const container = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ antialias: !testMode, preserveDrawingBuffer: true });
renderer.setPixelRatio(testMode ? 1 : window.devicePixelRatio);
container.appendChild(renderer.domElement);
const world = new THREE.Scene();
world.background = new THREE.Color(0xf4f4f0);
THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
const camera = new THREE.PerspectiveCamera(45, 1, 0.001, 1000);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, renderer.domElement);
controls.enableDamping = !testMode;
world.add(new THREE.HemisphereLight(0xffffff, 0x808080, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(1, -2, 3);
world.add(sun);

let sceneInfo = null;
let reach = 1;
const armGroup = new THREE.Group();
world.add(armGroup);
let links = [], joints = [], pedestal = null;
const linkMaterial = new THREE.MeshBasicMaterial({ color: LINK_COLOR });  // unlit: exact colour
const jointMaterial = new THREE.MeshLambertMaterial({ color: JOINT_COLOR });
const traceGeometry = new THREE.BufferGeometry();
traceGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(TRACE_POINTS * 3), 3));
traceGeometry.setDrawRange(0, 0);
const trace = new THREE.Line(traceGeometry, new THREE.LineBasicMaterial({ color: TRACE_COLOR }));
world.add(trace);
let traceCount = 0;
// The partner path as the partner travels it (imp/viewer/partner's path point): the lemniscate
// appears without the viewer knowing the trajectory. The dashed pathLine is the whole path
// from the viewer's --trajectory, when it has one.
const pathTraceGeometry = new THREE.BufferGeometry();
pathTraceGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(TRACE_POINTS * 3), 3));
pathTraceGeometry.setDrawRange(0, 0);
world.add(new THREE.Line(pathTraceGeometry, new THREE.LineBasicMaterial({ color: PATH_COLOR })));
let pathTraceCount = 0;
let pathLine = null;
const partnerBody = new THREE.Mesh(new THREE.SphereGeometry(1, 24, 16),
                                   new THREE.MeshBasicMaterial({ color: PARTNER_COLOR }));
partnerBody.visible = false;
world.add(partnerBody);
const springGeometry = new THREE.BufferGeometry();
springGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(2 * 3 * 40), 3));
const spring = new THREE.Line(springGeometry, new THREE.LineBasicMaterial({ color: SPRING_COLOR }));
spring.visible = false;
world.add(spring);

// Appends p to a trace of TRACE_POINTS points (the oldest dropped when full).
function extend(geometry, count, p) {
  const pos = geometry.attributes.position;
  if (count < TRACE_POINTS) {
    pos.setXYZ(count++, p.x, p.y, p.z);
  } else {
    pos.array.copyWithin(0, 3);
    pos.setXYZ(TRACE_POINTS - 1, p.x, p.y, p.z);
  }
  pos.needsUpdate = true;
  geometry.setDrawRange(0, count);
  return count;
}

function homeCamera() {
  const arm = sceneInfo ? sceneInfo.arms[sceneInfo.learner] : null;
  const base = arm ? new THREE.Vector3(...arm.base.position) : new THREE.Vector3();
  // Centred on the first joint, far enough that every posture (a sphere of the links' length
  // around it) is in view; looking along +y at the arm's x-z plane, a little from above.
  const target = base.clone().add(new THREE.Vector3(0, 0, arm ? arm.base.height : 0));
  const links = arm ? arm.links.reduce((s, l) => s + l.length, 0) : reach;
  const distance = 1.1 * links / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2));
  camera.position.copy(target).add(new THREE.Vector3(0.2, -1, 0.3).normalize().multiplyScalar(distance));
  controls.target.copy(target);
  camera.near = reach / 1000;
  camera.far = reach * 100;
  camera.updateProjectionMatrix();
  controls.update();
}

function buildScene(info) {
  sceneInfo = info;
  armGroup.clear();
  const arm = info.arms[info.learner];
  reach = arm.base.height + arm.links.reduce((s, l) => s + l.length, 0);
  const radius = (l) => Math.max(l.width / 2, reach * 0.012);
  links = arm.links.map((l) => {
    const m = new THREE.Mesh(new THREE.CylinderGeometry(radius(l), radius(l), 1, 20), linkMaterial);
    armGroup.add(m);
    return m;
  });
  joints = arm.joints.map((_, i) => {
    const r = radius(arm.links[i]) * 1.6;
    const m = new THREE.Mesh(new THREE.SphereGeometry(r, 20, 14), jointMaterial);
    armGroup.add(m);
    return m;
  });
  pedestal = new THREE.Mesh(new THREE.CylinderGeometry(reach * 0.02, reach * 0.03, 1, 20),
                            new THREE.MeshLambertMaterial({ color: 0x707070 }));
  armGroup.add(pedestal);
  const grid = new THREE.GridHelper(reach * 3, 12, 0xb0b0b0, 0xd8d8d8);
  grid.rotation.x = Math.PI / 2;  // GridHelper lies in x-z; the world's floor is x-y
  grid.position.set(...arm.base.position);
  armGroup.add(grid);
  if (pathLine) world.remove(pathLine);
  pathLine = null;
  if (info.path && info.path.length > 1) {
    const g = new THREE.BufferGeometry().setFromPoints(info.path.map((p) => new THREE.Vector3(...p)));
    pathLine = new THREE.Line(g, new THREE.LineDashedMaterial({ color: PATH_COLOR, dashSize: reach / 60, gapSize: reach / 90 }));
    pathLine.computeLineDistances();
    world.add(pathLine);
  }
  partnerBody.scale.setScalar(reach * 0.03);
  homeCamera();
  legend(arm.joints.map((j) => j.name));
}

// A cylinder (height 1 along y) stretched between a and b.
function place(mesh, a, b) {
  const d = new THREE.Vector3().subVectors(b, a);
  mesh.position.copy(a).addScaledVector(d, 0.5);
  mesh.scale.set(1, Math.max(d.length(), 1e-9), 1);
  mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), d.clone().normalize());
}

function drawArm(state) {
  if (!sceneInfo || state.points.length < 2) return;
  const p = state.points.map((v) => new THREE.Vector3(...v));
  place(pedestal, p[0], p[1]);
  for (let i = 0; i < links.length; ++i) place(links[i], p[i + 1], p[i + 2]);
  for (let i = 0; i < joints.length; ++i) joints[i].position.copy(p[i + 1]);
  traceCount = extend(traceGeometry, traceCount, p[p.length - 1]);
}

// The partner body, the spring (a zigzag from its anchor on the end effector to the body) and
// the path point's trace, from one imp/viewer/partner message.
function drawPartner(m) {
  const ok = !m.error && [m.position, m.anchor, m.path].every((v) => Array.isArray(v) && v.length === 3);
  partnerBody.visible = spring.visible = ok && !!sceneInfo;
  if (!partnerBody.visible) return;
  const body = new THREE.Vector3(...m.position), tip = new THREE.Vector3(...m.anchor);
  partnerBody.position.copy(body);
  const sp = springGeometry.attributes.position;
  const n = sp.count, d = new THREE.Vector3().subVectors(body, tip);
  const side = new THREE.Vector3(0, 1, 0).cross(d);
  if (side.lengthSq() < 1e-18) side.set(1, 0, 0);  // a spring along y
  side.normalize().multiplyScalar(reach * 0.015);
  for (let k = 0; k < n; ++k) {
    const t = k / (n - 1);
    const zig = k === 0 || k === n - 1 ? 0 : (k % 2 ? 1 : -1);
    sp.setXYZ(k, tip.x + d.x * t + side.x * zig, tip.y + d.y * t + side.y * zig, tip.z + d.z * t + side.z * zig);
  }
  sp.needsUpdate = true;
  pathTraceCount = extend(pathTraceGeometry, pathTraceCount, new THREE.Vector3(...m.path));
}

function resize() {
  const w = container.clientWidth, h = container.clientHeight;
  renderer.setSize(w, h, true);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);
resize();

// ---- strips ----
const history = [];  // {t (s), q[], energy}
function legend(names) {
  document.getElementById('angles-legend').innerHTML =
    names.map((n, i) => `<span style="color:${STRIP_COLORS[i % STRIP_COLORS.length]}">■ ${n}</span>`).join('');
}
function strip(canvas, series, colors) {
  const g = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height;
  g.clearRect(0, 0, w, h);
  if (history.length < 2) return;
  const t1 = history[history.length - 1].t, t0 = t1 - STRIP_SECONDS;
  let lo = Infinity, hi = -Infinity;
  for (const s of series) for (const e of history) { const v = s(e); if (v != null) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }
  if (!isFinite(lo)) return;
  if (hi - lo < 1e-9) { hi += 0.5; lo -= 0.5; }
  const pad = (hi - lo) * 0.08; lo -= pad; hi += pad;
  g.fillStyle = '#888'; g.font = '10px sans-serif';
  g.fillText(hi.toPrecision(3), 2, 10); g.fillText(lo.toPrecision(3), 2, h - 3);
  series.forEach((s, i) => {
    g.strokeStyle = colors[i % colors.length]; g.lineWidth = 1.2; g.beginPath();
    let started = false;
    for (const e of history) {
      const v = s(e); if (v == null || e.t < t0) continue;
      const x = (e.t - t0) / STRIP_SECONDS * w, y = h - (v - lo) / (hi - lo) * h;
      if (started) g.lineTo(x, y); else { g.moveTo(x, y); started = true; }
    }
    g.stroke();
  });
}
function drawStrips() {
  const n = history.length ? history[history.length - 1].q.length : 0;
  strip(document.getElementById('angles'), [...Array(n).keys()].map((i) => (e) => e.q[i]), STRIP_COLORS);
  strip(document.getElementById('energy'), [(e) => e.energy], ['#303030']);
}

// ---- play / pause ----
let paused = false;
const playButton = document.getElementById('play');
function setPaused(p) { paused = p; playButton.textContent = p ? 'play' : 'pause'; }
playButton.onclick = () => setPaused(!paused);
window.addEventListener('keydown', (e) => { if (e.code === 'Space') { setPaused(!paused); e.preventDefault(); } });
document.getElementById('clear').onclick = () => {
  traceCount = pathTraceCount = 0;
  traceGeometry.setDrawRange(0, 0);
  pathTraceGeometry.setDrawRange(0, 0);
};
document.getElementById('reset').onclick = homeCamera;

// ---- the Foxglove WebSocket client ----
const statusBox = document.getElementById('status');
let last = null, lastPartner = null, received = 0, partnersDrawn = 0, firstError = '', testDone = false;
function showStatus(connection) {
  const s = last;
  statusBox.textContent = `${connection}\n` + (s ? `arm ${s.arm_id} #${s.sequence_number}  ${['unconfigured', 'inactive', 'active', 'fault', 'estop'][s.lifecycle] || s.lifecycle}` +
    `  torque ${s.torque_enabled ? 'on' : 'off'}\nq = [${s.q.map((v) => v.toFixed(3)).join(', ')}]` +
    (s.energy != null ? `\nE = ${s.energy.toFixed(4)} J` : '') + (s.error ? `\n${s.error}` : '') : 'no state yet') +
    (lastPartner ? `\npartner: spring ${Math.hypot(...lastPartner.force).toFixed(3)} N, ${lastPartner.spring_energy.toFixed(4)} J` +
      (lastPartner.error ? ` (${lastPartner.error})` : '') : '') +
    (firstError ? `\nserver: ${firstError}` : '') + (paused ? '\n(paused)' : '');
}
let connection = 'connecting…';
const channelsByTopic = new Map();
const subscriptionTopic = new Map();
function connect() {
  const ws = new WebSocket(wsUrl, ['foxglove.websocket.v1']);
  ws.binaryType = 'arraybuffer';
  ws.onopen = () => { connection = `connected to ${wsUrl}`; showStatus(connection); };
  ws.onclose = () => { connection = 'disconnected, retrying…'; showStatus(connection); setTimeout(connect, 1000); };
  ws.onmessage = (ev) => {
    if (typeof ev.data === 'string') {
      const m = JSON.parse(ev.data);
      if (m.op === 'advertise') {
        const subs = [];
        for (const c of m.channels) {
          channelsByTopic.set(c.topic, c);
          if (['imp/viewer/scene', 'imp/viewer/arm', 'imp/viewer/partner'].includes(c.topic) && c.encoding === 'json') {
            const id = subs.length + subscriptionTopic.size + 1;
            subscriptionTopic.set(id, c.topic);
            subs.push({ id, channelId: c.id });
          }
        }
        if (subs.length) ws.send(JSON.stringify({ op: 'subscribe', subscriptions: subs }));
      } else if (m.op === 'status' && m.level >= 1 && !firstError) {
        firstError = m.message;
      }
      return;
    }
    const view = new DataView(ev.data);
    if (view.getUint8(0) !== 1) return;
    const topic = subscriptionTopic.get(view.getUint32(1, true));
    const body = JSON.parse(new TextDecoder().decode(new Uint8Array(ev.data, 13)));
    if (topic === 'imp/viewer/scene') { buildScene(body); return; }
    if (paused) return;
    if (topic === 'imp/viewer/arm') onState(body);
    else if (topic === 'imp/viewer/partner') onPartner(body);
  };
}

function onPartner(m) {
  lastPartner = m; ++partnersDrawn;
  drawPartner(m);
}

function onState(s) {
  last = s; ++received;
  drawArm(s);
  history.push({ t: s.time_ns / 1e9, q: s.q, energy: s.energy });
  while (history.length > 2 && history[history.length - 1].t - history[0].t > STRIP_SECONDS) history.shift();
  window.__impDrawn = received;  // states drawn so far (tests of play/pause read it)
  if (testMode && !testDone && received >= testFrames && sceneInfo) finishTest();
}

// ---- test mode: what was drawn, where it is on the screen ----
function project(points) {
  const r = renderer.domElement.getBoundingClientRect();
  return points.map((p) => {
    const v = new THREE.Vector3(...p).project(camera);
    return [r.left + (v.x + 1) / 2 * r.width, r.top + (1 - v.y) / 2 * r.height];
  });
}
window.__impProject = project;
function finishTest() {
  testDone = true;
  setPaused(true);
  controls.update();
  renderer.render(world, camera);
  drawStrips();
  showStatus(connection);
  const pts = last.points;
  const mids = [];
  for (let i = 1; i + 1 < pts.length; ++i) mids.push(pts[i].map((v, k) => (v + pts[i + 1][k]) / 2));
  window.__impTest = {
    sequence_number: last.sequence_number, q: last.q, points: pts,
    joints_px: project(pts), link_midpoints_px: project(mids),
    link_color: [(LINK_COLOR >> 16) & 255, (LINK_COLOR >> 8) & 255, LINK_COLOR & 255],
    base: sceneInfo.arms[sceneInfo.learner].base.position, received,
    // The partner as drawn (null when no partner message came): its sample, where its body's
    // centre and a point on its rim (the radius on the screen) project, the spring's ends.
    partner: lastPartner && partnerBody.visible ? {
      sequence_number: lastPartner.sequence_number, position: lastPartner.position,
      anchor: lastPartner.anchor, drawn: partnersDrawn,
      centre_px: project([lastPartner.position])[0],
      radius_px: (() => {
        const [c] = project([lastPartner.position]);
        const right = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 0).multiplyScalar(partnerBody.scale.x);
        const [e] = project([new THREE.Vector3(...lastPartner.position).add(right).toArray()]);
        return Math.hypot(e[0] - c[0], e[1] - c[1]);
      })(),
      spring_px: project([lastPartner.anchor, lastPartner.position]),
      color: [(PARTNER_COLOR >> 16) & 255, (PARTNER_COLOR >> 8) & 255, PARTNER_COLOR & 255],
    } : null,
    view: (() => { const r = renderer.domElement.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; })(),
  };
  document.title = 'imp viewer: test ready';
}

let lastStrip = 0;
function frame(now) {
  requestAnimationFrame(frame);
  if (testMode && paused) return;
  controls.update();
  renderer.render(world, camera);
  if (now - lastStrip > 100) { drawStrips(); showStatus(connection); lastStrip = now; }
}
requestAnimationFrame(frame);
connect();
