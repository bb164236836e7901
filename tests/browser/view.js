// Loads the .glb named by ?model= as a plain glTF viewer would: three.js defaults
// (sRGB output, no tone mapping, physically based lights), the file's first camera,
// its KHR_lights_punctual lights, and its ambient light from the scene's extras
// (glTF has no ambient light; kinegraph writes a ready-made three.js AmbientLight
// colour and intensity there). window.viewer resolves to {renderAt, clips, ...};
// renderAt(t, "film") plays the clip `film`, renderAt(t, "segments") schedules the
// segment clips by their start times instead, as docs/formats.md describes.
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
  const filmAction = film ? mixer.clipAction(film) : null;

  // the segment clips, scheduled by their start times in the scene extras: a clip
  // plays from its start, holds its last pose after its end, and gives way to a
  // later segment that moves the same nodes
  const spans = extras.segments || {};
  const segments = gltf.animations.filter((clip) => clip.name in spans).map((clip) => {
    const action = mixer.clipAction(clip);
    action.setLoop(THREE.LoopOnce);
    action.clampWhenFinished = true;
    const [start, end] = spans[clip.name];
    const nodes = new Set(clip.tracks.map((track) => track.name.split(".")[0]));
    return { action, start, end, nodes };
  });

  function pose(seconds, mode) {
    if (mode === "segments") {
      if (filmAction) filmAction.stop();
      for (const s of segments) {
        const later = segments.some((o) => o !== s && o.start > s.start && o.start <= seconds &&
                                           [...o.nodes].some((n) => s.nodes.has(n)));
        if (seconds >= s.start && !later) {
          s.action.play();
          s.action.paused = false;
          s.action.time = Math.min(seconds, s.end) - s.start;
        } else {
          s.action.stop();
        }
      }
      mixer.update(0);
    } else {
      for (const s of segments) s.action.stop();
      if (filmAction) filmAction.play();
      mixer.setTime(seconds);
    }
  }

  function renderAt(seconds, mode = "film") {
    pose(seconds, mode);
    scene.updateMatrixWorld(true);
    renderer.render(scene, camera);
    return renderer.domElement.toDataURL("image/png");
  }
  const gl = renderer.getContext();
  return { renderAt, clips: gltf.animations.map((clip) => clip.name),
           glRenderer: gl.getParameter(gl.RENDERER) };
}

window.viewer = open();
