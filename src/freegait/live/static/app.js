// freegait drive: the live view. Draws what the server sends, sends what the operator does.
import * as THREE from "three";
import { OrbitControls } from "three/addons/OrbitControls.js";

const PHASE_SECONDS = 5.0;   // span of the phase strip
const $ = (id) => document.getElementById(id);

const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
$("view").appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xdfe6ea);
const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 50);
camera.up.set(0, 0, 1);
camera.position.set(-0.75, -0.95, 0.75);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(0, 0, 0.1);
scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(2, -3, 5);
scene.add(sun);

let body = null, legLines = null, feet = [], support = null, keys = {}, legNames = [];
const phases = [];   // [t, stance[]] samples for the phase strip

function resize() {
  const w = window.innerWidth, h = window.innerHeight;
  renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener("resize", resize);
resize();

function buildTerrain(t) {
  const geom = new THREE.BufferGeometry();
  const n = t.nx * t.ny, pos = new Float32Array(3 * n), col = new Float32Array(3 * n);
  let lo = Infinity, hi = -Infinity;
  for (const h of t.heights) { lo = Math.min(lo, h); hi = Math.max(hi, h); }
  const span = Math.max(hi - lo, 1e-6);
  for (let j = 0; j < t.ny; j++) {
    for (let i = 0; i < t.nx; i++) {
      const k = j * t.nx + i, h = t.heights[k], s = (h - lo) / span;
      pos.set([t.x_min + i * t.resolution, t.y_min + j * t.resolution, h], 3 * k);
      const checker = ((Math.floor(i / 5) + Math.floor(j / 5)) % 2) * 0.05;
      col.set([0.45 + 0.35 * s + checker, 0.52 + 0.25 * s + checker, 0.42 + 0.1 * s + checker], 3 * k);
    }
  }
  const index = [];
  for (let j = 0; j + 1 < t.ny; j++) {
    for (let i = 0; i + 1 < t.nx; i++) {
      const a = j * t.nx + i, b = a + 1, c = a + t.nx, d = c + 1;
      index.push(a, b, d, a, d, c);
    }
  }
  geom.setIndex(index);
  geom.setAttribute("position", new THREE.BufferAttribute(pos, 3));
  geom.setAttribute("color", new THREE.BufferAttribute(col, 3));
  geom.computeVertexNormals();
  const mat = new THREE.MeshLambertMaterial({ vertexColors: true });
  scene.add(new THREE.Mesh(geom, mat));
}

function buildRobot(msg) {
  const [l, w, h] = msg.body_size;
  body = new THREE.Mesh(new THREE.BoxGeometry(l, w, h),
                        new THREE.MeshLambertMaterial({ color: 0x2f5d8a }));
  body.matrixAutoUpdate = false;
  scene.add(body);
  const n = msg.leg_names.length;
  const lineGeom = new THREE.BufferGeometry();
  lineGeom.setAttribute("position", new THREE.BufferAttribute(new Float32Array(n * 3 * 2 * 3), 3));
  legLines = new THREE.LineSegments(lineGeom, new THREE.LineBasicMaterial({ color: 0x1b1f23 }));
  legLines.frustumCulled = false;   // the geometry changes every frame
  scene.add(legLines);
  for (let i = 0; i < n; i++) {
    const foot = new THREE.Mesh(new THREE.SphereGeometry(0.012, 12, 8),
                                new THREE.MeshLambertMaterial({ color: 0x999999 }));
    feet.push(foot);
    scene.add(foot);
  }
  const polyGeom = new THREE.BufferGeometry();
  polyGeom.setAttribute("position", new THREE.BufferAttribute(new Float32Array(3 * (n + 1)), 3));
  support = new THREE.LineLoop(polyGeom, new THREE.LineBasicMaterial({ color: 0x1a9e35 }));
  support.frustumCulled = false;
  scene.add(support);
}

function showState(s) {
  const r = s.body_rotation, p = s.body_xyz;
  body.matrix.set(r[0][0], r[0][1], r[0][2], p[0], r[1][0], r[1][1], r[1][2], p[1],
                  r[2][0], r[2][1], r[2][2], p[2], 0, 0, 0, 1);
  const lines = legLines.geometry.attributes.position;
  let k = 0;
  s.legs.forEach((pts, i) => {
    for (let j = 0; j < 3; j++) { lines.setXYZ(k++, ...pts[j]); lines.setXYZ(k++, ...pts[j + 1]); }
    feet[i].position.set(...pts[3]);
    feet[i].material.color.setHex(s.contact[i] ? (s.stance[i] ? 0x1a9e35 : 0xe0a000) : 0x8fa3b5);
  });
  lines.needsUpdate = true;
  const poly = support.geometry.attributes.position;
  s.support.forEach((q, i) => poly.setXYZ(i, q[0], q[1], q[2] + 0.01));
  support.geometry.setDrawRange(0, s.support.length);
  poly.needsUpdate = true;
  // Follow the robot: move camera and target by the body's displacement.
  const delta = new THREE.Vector3(p[0], p[1], p[2]).sub(controls.target);
  controls.target.add(delta);
  camera.position.add(delta);
  showReadouts(s);
}

function showReadouts(s) {
  $("time").textContent = `${s.t.toFixed(2)} s` + (s.paused ? "  (paused)" : "") +
    (s.lagging ? "  (behind real time)" : "");
  $("command").textContent = s.command;
  const [vx, vy, wz] = s.twist;
  $("twist").textContent = `vx ${vx.toFixed(2)}  vy ${vy.toFixed(2)} m/s  wz ${wz.toFixed(2)} rad/s`;
  $("level").textContent = `${Math.round(100 * s.level)} % of the limits`;
  $("speed").textContent = `${s.speed_mps.toFixed(3)} m/s over the last second`;
  $("distance").textContent = `${s.distance_m.toFixed(3)} m from the start`;
  $("margin").textContent = s.margin_m === null ? "no support" : `${(1000 * s.margin_m).toFixed(0)} mm`;
  $("falls").textContent = String(s.falls);
  $("alert").textContent = s.fallen ? "FALLEN" : (s.stalled ? "STALLED" : "");
  phases.push([s.t, s.stance]);
  while (phases.length && (phases[0][0] > s.t || s.t - phases[0][0] > PHASE_SECONDS)) phases.shift();
  drawPhases(s.t);
}

function drawPhases(now) {
  // An SVG strip: a canvas here leaves a ghost copy in headless Chromium's screenshots.
  const n = legNames.length, width = 270, row = 16, left = 24, span = width - left;
  const x = (t) => left + span * (1 - (now - t) / PHASE_SECONDS);
  let svg = `<svg xmlns="http://www.w3.org/2000/svg" width="${width}" height="${row * n}">`;
  for (let i = 0; i < n; i++) {
    svg += `<text x="1" y="${row * i + 12}" font-size="10">${legNames[i]}</text>`;
    svg += `<rect x="${left}" y="${row * i + 1}" width="${span}" height="${row - 2}" fill="#e8edf0"/>`;
    let from = null;
    phases.forEach(([t, stance], k) => {
      const last = k === phases.length - 1;
      if (stance[i] && from === null) from = t;
      if (from !== null && (!stance[i] || last)) {
        svg += `<rect x="${x(from)}" y="${row * i + 1}" width="${Math.max(x(t) - x(from), 1)}" ` +
               `height="${row - 2}" fill="#2b3a46"/>`;
        from = null;
      }
    });
  }
  $("phases").innerHTML = svg + "</svg>";
}

const socket = new WebSocket(`ws://${location.host}/ws`);
function send(action) {
  if (socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify({ action }));
}
socket.onmessage = (event) => {
  const msg = JSON.parse(event.data);
  if (msg.type === "scene") {
    keys = msg.keys;
    legNames = msg.leg_names;
    buildTerrain(msg.terrain);
    buildRobot(msg);
    window.freegaitView = { body, legLines, feet, support };   // for tests and the console
    const byAction = {};
    for (const [key, action] of Object.entries(keys)) {
      (byAction[action] = byAction[action] || []).push(key === " " ? "space" : key);
    }
    $("help").textContent = Object.entries(byAction)
      .map(([a, k]) => `${a.padEnd(11)} ${k.join(" ")}`).join("\n");
  } else if (msg.type === "state" && body) {
    showState(msg);
    controls.update();
    requestRender();
  }
};
socket.onclose = () => { $("alert").textContent = "disconnected from the server"; };

window.addEventListener("keydown", (event) => {
  if (event.repeat) return;
  const key = event.key.length === 1 ? event.key.toLowerCase() : event.key;
  if (key in keys) { event.preventDefault(); send(keys[key]); }
});
for (const button of document.querySelectorAll("#pad button")) {
  button.addEventListener("click", () => send(button.dataset.action));
}

// Draw on demand (a new state, a camera move), not every animation frame: a software
// renderer then costs the simulation little.
let pending = false;
function requestRender() {
  if (pending) return;
  pending = true;
  requestAnimationFrame(() => { pending = false; renderer.render(scene, camera); });
}
controls.addEventListener("change", requestRender);
window.addEventListener("resize", requestRender);
