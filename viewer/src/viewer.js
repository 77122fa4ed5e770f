// The wavelux walkthrough viewer: shows a solution exported with `wavelux solve --export-gltf`
// from the solve's camera, with the radiance it stores (_RADIANCE) tone mapped as the program's
// PNG previews are: clamp(L · 2^exposure, 0, 1), then the sRGB curve. Files without _RADIANCE
// are shown with their COLOR_0.
//
// Query parameters: ?capture (no panel, canvas at the export camera's pixel size) and
// ?exposure=STOPS. The page sets window.wavelux = { ready, error, frameMs } for tests.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { EXRLoader } from 'three/addons/loaders/EXRLoader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';

const state = (window.wavelux = { ready: false, error: null, frameMs: null, lightmapPages: 0, hdrPages: 0 });
const params = new URLSearchParams(location.search);
const capture = params.has('capture');
if (capture) document.body.classList.add('capture');
const statusLine = document.getElementById('status');

function fail(message) {
  state.error = String(message);
  statusLine.textContent = 'error: ' + state.error;
  console.error(state.error);
}

const vertexShader = `
  in vec3 _radiance;
  centroid out vec3 vRadiance;
  void main() {
    vRadiance = _radiance;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
  }`;
// The scene pass writes L · 2^exposure, linear and unclamped, into a multisampled float target,
// so a pixel averages its samples in linear light as the program's display does; the output
// pass then clamps to [0, 1] and applies the sRGB curve.
const fragmentShader = `
  uniform float scale;
  centroid in vec3 vRadiance;
  out vec4 color;
  void main() { color = vec4(max(vRadiance * scale, 0.0), 1.0); }`;
const outputShader = `
  uniform sampler2D image;
  varying vec2 vUv;
  vec3 srgb(vec3 c) {
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
  }
  void main() { gl_FragColor = vec4(srgb(clamp(texture2D(image, vUv).rgb, 0.0, 1.0)), 1.0); }`;

// Lightmapped files (solve --export-gltf-lightmaps): the pages' linear radiance from their
// OpenEXR files when the folder has them (baked = 1); else the glb's 8-bit pages, which hold
// clamp(L · 2^exposure_at_export) sRGB-encoded: the GPU decodes them on sampling (sRGB
// textures) and the shader undoes the export's exposure (baked = 2^exposure) before the
// slider's.
// Centroid interpolation: a multisample outside its triangle (at silhouettes, on faces seen
// edge-on) takes the coordinate at the covered part's centre instead of extrapolating past the
// chart's gutter into a neighbouring chart.
const lightmapVertexShader = `
  in vec2 lightmapUv;
  centroid out vec2 vUv;
  void main() {
    vUv = lightmapUv;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
  }`;
const lightmapFragmentShader = `
  uniform sampler2D lightmap;
  uniform float scale;
  uniform float baked;
  uniform float flipV;
  centroid in vec2 vUv;
  out vec4 color;
  void main() {
    vec2 uv = vec2(vUv.x, mix(vUv.y, 1.0 - vUv.y, flipV));
    color = vec4(texture(lightmap, uv).rgb * (scale / baked), 1.0);
  }`;

const canvas = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
const target = new THREE.WebGLRenderTarget(1, 1, { samples: 4, type: THREE.HalfFloatType });
const output = new THREE.Mesh(new THREE.PlaneGeometry(2, 2), new THREE.ShaderMaterial({
  uniforms: { image: { value: target.texture } },
  vertexShader: 'varying vec2 vUv; void main() { vUv = uv; gl_Position = vec4(position.xy, 0.0, 1.0); }',
  fragmentShader: outputShader,
  depthTest: false,
  depthWrite: false,
}));
output.frustumCulled = false;
const outputScene = new THREE.Scene().add(output);
const outputCamera = new THREE.OrthographicCamera(-1, 1, 1, -1, 0, 1);
const scene = new THREE.Scene();
const radianceMaterial = new THREE.ShaderMaterial({
  uniforms: { scale: { value: 1 } },
  vertexShader,
  fragmentShader,
  glslVersion: THREE.GLSL3,
});
// Files without _RADIANCE: their COLOR_0 (linear) as it is.
const colorMaterial = new THREE.MeshBasicMaterial({ vertexColors: true });
let camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
let home = null;  // the export camera: position, quaternion, target
let controls = null;
let clusterBoxes = null;
const keys = new Set();

function resize() {
  const w = capture && home ? home.width : window.innerWidth;
  const h = capture && home ? home.height : window.innerHeight;
  renderer.setSize(w, h, false);
  // 2 × 2 supersampling of 4× multisampling: 16 samples per pixel, averaged by the output
  // pass's bilinear fetch at each pixel's centre.
  target.setSize(2 * w, 2 * h);
  canvas.style.width = w + 'px';
  canvas.style.height = h + 'px';
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}

function setExposure(stops) {
  radianceMaterial.uniforms.scale.value = Math.pow(2, stops);
  document.getElementById('exposure').value = stops;
  document.getElementById('exposure-value').textContent = Number(stops).toFixed(1);
}

function resetCamera() {
  camera.position.copy(home.position);
  camera.quaternion.copy(home.quaternion);
  controls.target.copy(home.target);
  controls.update();
}

function makeClusterBoxes(boxes) {
  const positions = [];
  const corner = (b, k) => [k & 1 ? b[3] : b[0], k & 2 ? b[4] : b[1], k & 4 ? b[5] : b[2]];
  const edges = [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7], [0, 4], [1, 5], [2, 6], [3, 7]];
  for (const b of boxes) for (const [a, c] of edges) positions.push(...corner(b, a), ...corner(b, c));
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  const lines = new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color: 0x40c0ff }));
  lines.visible = false;
  return lines;
}

let lastFrame = performance.now();
function render() {
  const now = performance.now();
  const dt = (now - lastFrame) / 1000;
  lastFrame = now;
  if (controls && document.getElementById('mode').value === 'fly' && keys.size) {
    const speed = home.reach * 0.3 * dt;
    const move = new THREE.Vector3(
      (keys.has('d') ? 1 : 0) - (keys.has('a') ? 1 : 0),
      (keys.has('e') ? 1 : 0) - (keys.has('q') ? 1 : 0),
      (keys.has('s') ? 1 : 0) - (keys.has('w') ? 1 : 0)).multiplyScalar(speed);
    move.applyQuaternion(camera.quaternion);
    camera.position.add(move);
    controls.target.add(move);
  }
  if (controls) controls.update();
  const start = performance.now();
  renderer.setRenderTarget(target);
  renderer.render(scene, camera);
  renderer.setRenderTarget(null);
  renderer.render(outputScene, outputCamera);
  state.frameMs = performance.now() - start;
}

async function main() {
  // Large exports come with EXT_meshopt_compression (solve --gltf-compression).
  const gltf = await new GLTFLoader().setMeshoptDecoder(MeshoptDecoder).loadAsync('./scene.glb');
  const info = gltf.scene.userData.wavelux || {};
  let elements = 0, hasRadiance = true;
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    hasRadiance = hasRadiance && !!o.geometry.getAttribute('_radiance');
    elements += o.geometry.index ? o.geometry.index.count / 3 : 0;
  });
  // The lightmaps' linear files `wavelux view` copied into the folder.
  const manifest = await (await fetch('./viewer.json')).json();
  const copied = new Set(manifest.lightmaps ?? []);
  const lightmaps = new Map();  // page → material
  const pages = info.lightmaps?.pages ?? [];
  const json = gltf.parser.json;
  let lightmapped = 0, hdrPages = 0;
  const pageOf = (mesh) => {
    const a = gltf.parser.associations.get(mesh);
    if (!a || a.meshes === undefined) return -1;
    const prim = json.meshes[a.meshes].primitives[a.primitives ?? 0];
    const tex = json.materials?.[prim.material]?.pbrMetallicRoughness?.baseColorTexture;
    return tex && tex.texCoord === 1 ? tex.index : -1;
  };
  const meshes = [];
  gltf.scene.traverse((o) => { if (o.isMesh) meshes.push(o); });
  for (const o of meshes) {
    const page = pageOf(o);
    if (page >= 0 && o.material.map && o.geometry.getAttribute('uv1')) {
      // The lightmap: its own attribute name, so three.js's built-in uv1 stays out of it.
      o.geometry.setAttribute('lightmapUv', o.geometry.getAttribute('uv1'));
      if (!lightmaps.has(page)) {
        let map = o.material.map, baked = Math.pow(2, info.exposure ?? 0), flipV = 0;
        const file = pages[page]?.file;
        if (file && copied.has(file)) {
          try {
            map = await new EXRLoader().setDataType(THREE.HalfFloatType).loadAsync('./' + file);
            // EXRLoader's rows run bottom to top; glTF's coordinates start at the top row.
            flipV = 1;
            map.magFilter = map.minFilter = THREE.LinearFilter;
            map.generateMipmaps = false;
            map.needsUpdate = true;
            baked = 1;
            ++hdrPages;
          } catch (e) {
            console.warn(`lightmap ${file}: ${e}; showing the 8-bit page`);
          }
        }
        lightmaps.set(page, new THREE.ShaderMaterial({
          uniforms: { lightmap: { value: map }, scale: radianceMaterial.uniforms.scale, baked: { value: baked }, flipV: { value: flipV } },
          vertexShader: lightmapVertexShader,
          fragmentShader: lightmapFragmentShader,
          glslVersion: THREE.GLSL3,
        }));
      }
      o.material = lightmaps.get(page);
      ++lightmapped;
    } else {
      o.material = hasRadiance ? radianceMaterial : colorMaterial;
    }
  }
  scene.add(gltf.scene);
  const bounds = new THREE.Box3().setFromObject(gltf.scene);
  const reach = bounds.isEmpty() ? 1 : bounds.getSize(new THREE.Vector3()).length();
  if (gltf.cameras.length) {
    const c = gltf.cameras[0];
    c.updateWorldMatrix(true, false);
    camera = new THREE.PerspectiveCamera(c.fov, c.aspect, c.near, c.far);
    c.matrixWorld.decompose(camera.position, camera.quaternion, new THREE.Vector3());
  } else {
    camera.position.copy(bounds.getCenter(new THREE.Vector3())).add(new THREE.Vector3(0, 0, reach));
    camera.far = 4 * reach;
  }
  const cameraNode = gltf.parser.json.nodes.find((n) => n.camera !== undefined);
  const forward = new THREE.Vector3(0, 0, -1).applyQuaternion(camera.quaternion);
  const centre = bounds.isEmpty() ? new THREE.Vector3() : bounds.getCenter(new THREE.Vector3());
  const distance = Math.max(1e-6 * reach, centre.clone().sub(camera.position).dot(forward));
  home = {
    position: camera.position.clone(),
    quaternion: camera.quaternion.clone(),
    target: camera.position.clone().addScaledVector(forward, distance),
    width: cameraNode?.extras?.width ?? 512,
    height: cameraNode?.extras?.height ?? 512,
    reach,
  };
  controls = new OrbitControls(camera, canvas);
  resetCamera();
  resize();

  setExposure(Number(params.get('exposure') ?? info.exposure ?? 0));
  document.getElementById('exposure').addEventListener('input', (e) => { setExposure(Number(e.target.value)); render(); });
  document.getElementById('wireframe').addEventListener('change', (e) => {
    radianceMaterial.wireframe = colorMaterial.wireframe = e.target.checked;
    for (const m of lightmaps.values()) m.wireframe = e.target.checked;
    render();
  });
  if (Array.isArray(info.clusters) && info.clusters.length) {
    clusterBoxes = makeClusterBoxes(info.clusters);
    scene.add(clusterBoxes);
    document.getElementById('clusters').addEventListener('change', (e) => { clusterBoxes.visible = e.target.checked; render(); });
  } else {
    document.getElementById('clusters-label').style.display = 'none';
  }
  document.getElementById('reset').addEventListener('click', () => { resetCamera(); render(); });
  window.addEventListener('resize', () => { resize(); render(); });
  window.addEventListener('keydown', (e) => keys.add(e.key.toLowerCase()));
  window.addEventListener('keyup', (e) => keys.delete(e.key.toLowerCase()));
  controls.addEventListener('change', render);
  renderer.setAnimationLoop(() => { if (keys.size) render(); });

  render();
  statusLine.textContent = `${info.source ?? 'scene.glb'}: ${info.elements ?? '?'} elements, ` +
    `${elements} triangles${lightmapped ? `, ${lightmaps.size} lightmap pages (${hdrPages} OpenEXR)` : ''}` +
    `${hasRadiance || lightmapped ? '' : ' (COLOR_0: no _RADIANCE attribute)'}`;
  state.lightmapPages = lightmaps.size;
  state.hdrPages = hdrPages;
  state.ready = true;
}

// One frame drawn and finished (a one-pixel read waits for the GPU), in milliseconds.
window.waveluxTimeFrame = () => {
  const gl = renderer.getContext();
  const start = performance.now();
  render();
  gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
  return performance.now() - start;
};
main().catch(fail);
window.addEventListener('error', (e) => fail(e.message));
