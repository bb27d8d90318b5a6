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
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position',
                        new THREE.BufferAttribute(floatsOf('vantage-xyz'), 3));
  geometry.setAttribute(
      'color', new THREE.BufferAttribute(bytesOf('vantage-rgb'), 3, true));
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

  // The default view matches the PNG's front view: along the cameras' mean
  // viewing direction (or the cloud's thinnest axis), raised a little.
  const camera = new THREE.PerspectiveCamera(
      50, window.innerWidth / window.innerHeight, extent * 1e-3, extent * 100);
  const up = new THREE.Vector3().fromArray(meta.up);
  const forward = new THREE.Vector3().fromArray(meta.forward);
  camera.up.copy(up);
  const controls = new OrbitControls(camera, renderer.domElement);
  function resetView() {
    const back = forward.clone().multiplyScalar(-1.1 * extent);
    camera.position.copy(back.add(up.clone().multiplyScalar(0.35 * extent)));
    controls.target.set(0, 0, 0);
    camera.lookAt(0, 0, 0);
    controls.update();
  }
  function render() { renderer.render(scene, camera); }
  controls.addEventListener('change', render);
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
  // For scripted checks (tests): the first frame is drawn.
  window.vantageViewer = { ready: true, pointsShown: meta.points_shown };
}

try {
  start();
} catch (e) {
  showError('The viewer failed: ' + e.message);
  throw e;
}
