// The page script of `vantage inspect --html`: reads the cloud and the
// camera frusta that the C++ side embedded in the page (base64 in <script>
// elements, see tools/render/html_viewer.cc) and shows them with three.js.
// Bundled with three.js into one minified script at build time.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

function bytesOf(id) {
  const element = document.getElementById(id);
  const text = element ? element.textContent.trim() : '';
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

function floatsOf(id) {
  const bytes = bytesOf(id);
  return new Float32Array(bytes.buffer, 0, bytes.byteLength / 4);
}

// Shuffles the points in place with a fixed seed (xorshift32), so that
// any prefix of them is an even sample of the cloud: the level of detail
// below draws a prefix while the view moves.
function shufflePoints(xyz, rgb) {
  let state = 2463534242;
  for (let i = xyz.length / 3 - 1; i > 0; --i) {
    state ^= state << 13;
    state ^= state >>> 17;
    state ^= state << 5;
    state >>>= 0;
    const j = state % (i + 1);
    for (let c = 0; c < 3; ++c) {
      const x = xyz[3 * i + c];
      xyz[3 * i + c] = xyz[3 * j + c];
      xyz[3 * j + c] = x;
      const r = rgb[3 * i + c];
      rgb[3 * i + c] = rgb[3 * j + c];
      rgb[3 * j + c] = r;
    }
  }
}

// While the view moves, frames should take about this long; fewer points
// are drawn until they do (never fewer than kMinMovingPoints).
const kFrameBudgetMs = 40;
const kMinMovingPoints = 20000;

function showError(message) {
  const box = document.getElementById('vantage-error');
  box.textContent = message;
  box.style.display = 'block';
}

function start() {
  const meta = JSON.parse(document.getElementById('vantage-meta').textContent);
  const canvasBox = document.getElementById('vantage-canvas');
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true });
  } catch (e) {
    showError('This browser cannot show WebGL: ' + e.message);
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setSize(window.innerWidth, window.innerHeight);
  renderer.setClearColor(0x1c1e20);
  canvasBox.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  const extent = Math.max(meta.extent, 1e-9);

  // Points: positions are relative to the scene centre (Float32 keeps its
  // precision near the origin), colours 0..255.
  const xyz = floatsOf('vantage-xyz');
  const rgb = bytesOf('vantage-rgb');
  shufflePoints(xyz, rgb);
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(xyz, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(rgb, 3, true));
  geometry.computeBoundingSphere();
  const material = new THREE.PointsMaterial(
      { size: meta.point_size, sizeAttenuation: false, vertexColors: true });
  const points = new THREE.Points(geometry, material);
  scene.add(points);

  let frusta = null;
  if (meta.segments > 0) {
    const lines = new THREE.BufferGeometry();
    lines.setAttribute(
        'position', new THREE.BufferAttribute(floatsOf('vantage-frusta'), 3));
    frusta = new THREE.LineSegments(
        lines, new THREE.LineBasicMaterial({ color: 0xff2020 }));
    scene.add(frusta);
  }

  // The opening view is the PNG's front view, framed in C++ by the same
  // rule (tools/render/render_view.h): looking along meta.view.look at the
  // middle of the dense part of the cloud, from far enough that its box
  // fills the window but for the margin, whatever the window's shape.
  // "reset view" comes back here.
  const kFovDeg = 50;
  const camera = new THREE.PerspectiveCamera(
      kFovDeg, window.innerWidth / window.innerHeight, extent * 1e-3,
      extent * 100);
  const view = meta.view;
  const target = new THREE.Vector3().fromArray(view.target);
  const look = new THREE.Vector3().fromArray(view.look).normalize();
  const up = new THREE.Vector3().fromArray(view.up).normalize();
  camera.up.copy(up);
  const controls = new OrbitControls(camera, renderer.domElement);
  function framingDistance() {
    const tanY = Math.tan(kFovDeg * Math.PI / 360);
    const tanX = tanY * camera.aspect;
    const usable = 1 - 2 * view.margin;
    return Math.max(view.height / 2 / tanY, view.width / 2 / tanX) / usable;
  }
  function resetView() {
    camera.position.copy(target)
        .add(look.clone().multiplyScalar(-framingDistance()));
    camera.up.copy(up);
    controls.target.copy(target);
    camera.lookAt(target);
    controls.update();
  }
  // Level of detail: during a drag only a prefix of the (shuffled) points
  // is drawn, halved while frames come slower than the budget and doubled
  // while they come much faster; the whole cloud is drawn when it ends.
  const total = xyz.length / 3;
  let moving = false;
  let movingCount = total;
  let lastChange = 0;
  function adapt(frameMs) {
    if (frameMs > 1.5 * kFrameBudgetMs) {
      movingCount = Math.max(Math.min(total, kMinMovingPoints),
                             Math.floor(movingCount / 2));
    } else if (frameMs < 0.5 * kFrameBudgetMs) {
      movingCount = Math.min(total, 2 * movingCount);
    }
  }
  function render() {
    geometry.setDrawRange(0, moving ? movingCount : total);
    renderer.render(scene, camera);
  }
  controls.addEventListener('start', () => {
    moving = true;
    lastChange = 0;
  });
  controls.addEventListener('change', () => {
    const now = performance.now();
    if (moving && lastChange > 0) adapt(now - lastChange);
    lastChange = now;
    render();
  });
  controls.addEventListener('end', () => {
    moving = false;
    render();
  });
  resetView();

  const size = document.getElementById('vantage-size');
  const sizeValue = document.getElementById('vantage-size-value');
  size.value = meta.point_size;
  sizeValue.textContent = meta.point_size;
  size.addEventListener('input', () => {
    material.size = Number(size.value);
    sizeValue.textContent = size.value;
    render();
  });
  const colour = document.getElementById('vantage-colour');
  colour.addEventListener('change', () => {
    material.vertexColors = colour.checked;
    material.color.set(colour.checked ? 0xffffff : 0xd0d0d0);
    material.needsUpdate = true;
    render();
  });
  const cameras = document.getElementById('vantage-cameras');
  cameras.disabled = frusta === null;
  cameras.addEventListener('change', () => {
    if (frusta) frusta.visible = cameras.checked;
    render();
  });
  document.getElementById('vantage-reset').addEventListener('click', () => {
    resetView();
    render();
  });
  window.addEventListener('resize', () => {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight);
    render();
  });

  const count = (n) => n.toLocaleString('en-US');
  let info = count(meta.points_shown) + ' points';
  if (meta.points_shown < meta.points_total) {
    info += ' (an even subsample of ' + count(meta.points_total) + ')';
  }
  if (meta.cameras > 0) info += ', ' + count(meta.cameras) + ' cameras';
  document.getElementById('vantage-info').textContent = info;
  if (!meta.has_colour) {
    document.getElementById('vantage-note').textContent =
        'The file has no colours: points are coloured by height.';
  }

  render();
  // For scripted checks (tests, tools/bench-viewer): the first frame is
  // drawn; orbitStep turns the view about the target as one step of a
  // mouse drag would (level of detail included) and returns the time the
  // frame took, once drawn; orbitEnd ends the drag and draws every point.
  const upAxis = up.clone();
  const pixel = new Uint8Array(4);
  function finishedFrameMs() {
    const t0 = performance.now();
    render();
    // Reading a pixel back waits for the frame (Chromium's finish() does
    // not).
    const gl = renderer.getContext();
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
    return performance.now() - t0;
  }
  window.vantageViewer = {
    ready: true,
    pointsShown: meta.points_shown,
    orbitStep(radians) {
      const offset = camera.position.clone().sub(controls.target);
      offset.applyAxisAngle(upAxis, radians);
      camera.position.copy(controls.target.clone().add(offset));
      camera.lookAt(controls.target);
      moving = true;
      const ms = finishedFrameMs();
      adapt(ms);
      return { ms, points: movingCount };
    },
    orbitEnd() {
      moving = false;
      return { ms: finishedFrameMs(), points: total };
    },
  };
}

try {
  start();
} catch (e) {
  showError('The viewer failed: ' + e.message);
  throw e;
}
