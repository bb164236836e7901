// Loads the .glb named by ?model= as a plain glTF viewer would: three.js defaults
// (sRGB output, no tone mapping, physically based lights), the file's first camera,
// its KHR_lights_punctual lights, and its ambient light from the scene's extras
// (glTF has no ambient light; kinegraph writes a ready-made three.js AmbientLight
// colour and intensity there). window.viewer resolves to {renderAt, clips, ...}.
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";

const params = new URLSearchParams(location.search);
const width = Number(params.get("w")), height = Number(params.get("h"));

async function open() {
  const renderer = new THREE.WebGLRenderer({ antialias: true, alpha: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(width, height);
  renderer.setClearColor(0x000000, 0);   // transparent: the alpha channel is the silhouette
  document.body.appendChild(renderer.domElement);

  const gltf = await new GLTFLoader().loadAsync(params.get("model"));
  const scene = gltf.scene;
  const camera = gltf.cameras[0];
  camera.aspect = width / height;         // the file's camera has no aspect ratio of its own
  camera.updateProjectionMatrix();
  const extras = scene.userData.kinegraph || {};
  for (const a of extras.ambient_light || []) {
    scene.add(new THREE.AmbientLight(new THREE.Color(...a.color), a.intensity));
  }
  const mixer = new THREE.AnimationMixer(scene);
  const film = gltf.animations.find((clip) => clip.name === "film");
  if (film) mixer.clipAction(film).play();

  function renderAt(seconds) {
    mixer.setTime(seconds);
    scene.updateMatrixWorld(true);
    renderer.render(scene, camera);
    return renderer.domElement.toDataURL("image/png");
  }
  const gl = renderer.getContext();
  return { renderAt, clips: gltf.animations.map((clip) => clip.name),
           glRenderer: gl.getParameter(gl.RENDERER) };
}

window.viewer = open();
