// dualposed's web view: connects back to the server that served it over foxglove.websocket.v1,
// subscribes to <prefix>pose/position_quaternion and <prefix>status, and draws every body live in
// 3D: an axes triad at its pose, a trail of its recent positions, its name and update rate.
// window.dualposeView is the page's state (bodies seen, last seq of each): the page test reads it.
import * as THREE from "three";
import { OrbitControls } from "/vendor/three/OrbitControls.js";
import { FoxgloveConnection } from "/protocol.js";

const TRAIL = 600; // positions kept per body
const RATE_WINDOW = 64; // updates the rate is measured over
const COLORS = [0x88c0d0, 0xebcb8b, 0xb48ead, 0xa3be8c, 0xd08770, 0x5e81ac, 0xbf616a, 0x8fbcbb];

const state = { connected: false, server: null, topics: [], messages: 0, bodies: {}, status: null, errors: [] };
window.dualposeView = state;

// ---- scene ------------------------------------------------------------------------------------------
const container = document.getElementById("view");
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
container.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x0f1419);
const camera = new THREE.PerspectiveCamera(50, 1, 0.01, 1e5);
camera.up.set(0, 0, 1); // z up, as the world frame of ROS and Foxglove
camera.position.set(-2.5, -3.5, 2.2);
const controls = new OrbitControls(camera, renderer.domElement);
let userMoved = false;
controls.addEventListener("start", () => (userMoved = true));
const grid = new THREE.GridHelper(20, 20, 0x4c566a, 0x2e3440);
grid.rotation.x = Math.PI / 2; // onto the xy plane
scene.add(grid);
scene.add(makeTriad(0.5, 0.35)); // the world frame, dimmer

function makeTriad(length, opacity = 1) {
  const group = new THREE.Group();
  const axes = [
    [new THREE.Vector3(1, 0, 0), 0xe06c75],
    [new THREE.Vector3(0, 1, 0), 0x98c379],
    [new THREE.Vector3(0, 0, 1), 0x61afef],
  ];
  for (const [dir, color] of axes) {
    const arrow = new THREE.ArrowHelper(dir, new THREE.Vector3(), length, color, 0.25 * length, 0.12 * length);
    for (const part of [arrow.line, arrow.cone]) {
      part.material.transparent = opacity < 1;
      part.material.opacity = opacity;
    }
    group.add(arrow);
  }
  return group;
}

function resize() {
  const w = container.clientWidth, h = container.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener("resize", resize);
resize();

// ---- bodies -----------------------------------------------------------------------------------------
const drawn = new Map(); // name -> { triad, trail, positions, count, label }

function bodyView(name) {
  let b = drawn.get(name);
  if (b) return b;
  const color = COLORS[drawn.size % COLORS.length];
  const triad = makeTriad(0.3);
  const positions = new Float32Array(3 * TRAIL);
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
  geometry.setDrawRange(0, 0);
  const trail = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color }));
  trail.frustumCulled = false;
  const label = document.createElement("div");
  label.className = "label";
  label.style.color = "#" + color.toString(16).padStart(6, "0");
  container.appendChild(label);
  scene.add(triad, trail);
  b = { triad, trail, positions, count: 0, label, arrivals: [] };
  drawn.set(name, b);
  return b;
}

/// One position_quaternion message: {"body","stamp_ns","seq","timestamp",{"position_quaternion"}}.
function onPose(m) {
  const p = m.position_quaternion.position, q = m.position_quaternion.orientation; // q = [w, x, y, z]
  const b = bodyView(m.body);
  b.triad.position.set(p[0], p[1], p[2]);
  b.triad.quaternion.set(q[1], q[2], q[3], q[0]);
  if (b.count === TRAIL) b.positions.copyWithin(0, 3); // drop the oldest
  else b.count++;
  b.positions.set(p, 3 * (b.count - 1));
  b.trail.geometry.attributes.position.needsUpdate = true;
  b.trail.geometry.setDrawRange(0, b.count);
  // The rate of the samples themselves: from the stamps (sec + nsec, exact), over the last updates.
  const t = m.timestamp.sec + 1e-9 * m.timestamp.nsec;
  b.arrivals.push(t);
  if (b.arrivals.length > RATE_WINDOW) b.arrivals.shift();
  const span = b.arrivals[b.arrivals.length - 1] - b.arrivals[0];
  const s = (state.bodies[m.body] ??= { updates: 0 });
  s.seq = m.seq;
  s.stamp = m.timestamp;
  s.position = p;
  s.orientation = q;
  s.updates++;
  s.rate_hz = span > 0 ? (b.arrivals.length - 1) / span : 0;
}

// ---- connection -------------------------------------------------------------------------------------
const decoder = new TextDecoder();
let prefix = "dualpose/";
const connection = new FoxgloveConnection(`ws://${location.host}/`, {
  open() {
    state.connected = true;
  },
  close() {
    state.connected = false;
  },
  serverInfo(msg) {
    state.server = msg.name;
  },
  advertise(channels) {
    for (const c of channels) state.topics.push(c.topic);
    const pose = channels.find((c) => c.topic.endsWith("pose/position_quaternion"));
    if (pose) prefix = pose.topic.slice(0, -"pose/position_quaternion".length);
    for (const topic of [prefix + "pose/position_quaternion", prefix + "status"])
      if (!connection.subscribe(topic)) state.errors.push("no channel " + topic);
  },
  status(msg) {
    state.errors.push(msg.message);
  },
  message(channel, _logTime, bytes) {
    state.messages++;
    const m = JSON.parse(decoder.decode(bytes));
    if (channel.topic === prefix + "status") state.status = m;
    else onPose(m);
  },
});

// ---- drawing ----------------------------------------------------------------------------------------
const table = document.getElementById("bodies");
let lastPanel = 0;

const corner = new THREE.Vector3();
function frameBodies() {
  if (userMoved || drawn.size === 0) return;
  const box = new THREE.Box3();
  for (const b of drawn.values()) {
    box.expandByPoint(b.triad.position);
    for (let i = 0; i < b.count; i += 10) box.expandByPoint(corner.fromArray(b.positions, 3 * i)); // the whole trail
  }
  const center = box.getCenter(new THREE.Vector3());
  const radius = Math.max(1.0, 0.5 * box.getSize(new THREE.Vector3()).length());
  controls.target.lerp(center, 0.1);
  const offset = new THREE.Vector3(-0.35, -0.9, 0.5).normalize().multiplyScalar(2.2 * radius);
  camera.position.lerp(center.clone().add(offset), 0.1);
}

function updatePanel(now) {
  if (now - lastPanel < 200) return;
  lastPanel = now;
  const conn = document.getElementById("conn");
  conn.textContent = state.connected ? "live" : "disconnected";
  conn.className = state.connected ? "ok" : "bad";
  document.getElementById("server").textContent = state.server ?? "";
  const rows = Object.entries(state.bodies).map(([name, s]) => {
    const [x, y, z] = s.position.map((v) => v.toFixed(3));
    return `<tr><td>${name.replace(/[<&]/g, "")}</td><td>${s.seq}</td><td>${s.rate_hz.toFixed(1)}</td><td>${x}</td><td>${y}</td><td>${z}</td></tr>`;
  });
  table.innerHTML = rows.join("");
  const st = state.status;
  document.getElementById("status").textContent = st
    ? `twists ${st.twists_received} received, ${st.twists_rejected} rejected; latency p50 ${st.latency_p50_us?.toFixed(1) ?? "-"} us`
    : "";
}

const projected = new THREE.Vector3();
function render(now) {
  requestAnimationFrame(render);
  frameBodies();
  controls.update();
  renderer.render(scene, camera);
  for (const [name, b] of drawn) {
    projected.copy(b.triad.position).project(camera);
    const visible = projected.z < 1;
    b.label.style.display = visible ? "" : "none";
    b.label.style.left = `${(0.5 + 0.5 * projected.x) * container.clientWidth}px`;
    b.label.style.top = `${(0.5 - 0.5 * projected.y) * container.clientHeight}px`;
    b.label.textContent = `${name}  ${state.bodies[name].rate_hz.toFixed(0)} Hz`;
  }
  updatePanel(now);
}
requestAnimationFrame(render);
