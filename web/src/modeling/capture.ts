/**
 * A picture of the viewport as `kinegraph still` draws the same project: the
 * scene's own camera (the glb's kinegraph camera), kinegraph's shading and the
 * document's background only (no grid, gizmos or selection), at a time (s) and a
 * size (pixels). `factor` renders factor × factor samples per pixel (kinegraph's
 * `--aa 4` is factor 2); the caller averages them.
 */
import * as THREE from "three";
import type { Studio } from "../studio";
import { isKinegraphMaterial } from "./shading";

/** The glb's camera (kinegraph marks its node `extras.kinegraph.role = "camera"`). */
export function sceneCamera(root: THREE.Object3D): THREE.PerspectiveCamera | undefined {
  let found: THREE.PerspectiveCamera | undefined;
  root.traverse((o) => {
    if (found) return;
    const kg = (o.userData as { kinegraph?: { role?: string } }).kinegraph;
    if ((o as THREE.PerspectiveCamera).isPerspectiveCamera && kg?.role === "camera") found = o as THREE.PerspectiveCamera;
  });
  return found;
}

/** The frame at `time`, as a PNG data URL of (width·factor) × (height·factor) pixels. */
export function capture(studio: Studio, time: number, width: number, height: number, factor = 1): string {
  const { scene, renderer } = studio.viewport;
  const source = sceneCamera(scene);
  if (!source) throw new Error("the loaded scene has no kinegraph camera yet");
  const mixer = studio.viewport.mixer();
  if (mixer) {
    const film = studio.viewport.clips().find((c) => c.name === "film") ?? studio.viewport.clips()[0];
    if (film) mixer.clipAction(film).play();
    mixer.setTime(time);
  }
  scene.updateMatrixWorld(true);
  const camera = new THREE.PerspectiveCamera(source.fov, width / height, source.near, source.far);
  source.matrixWorld.decompose(camera.position, camera.quaternion, camera.scale);
  camera.updateMatrixWorld(true);

  // show only what kinegraph draws: its meshes and the background
  const hidden: THREE.Object3D[] = [];
  scene.traverse((o) => {
    const drawable = (o as THREE.Mesh).isMesh || (o as THREE.Line).isLine || (o as THREE.Points).isPoints
      || (o as THREE.Sprite).isSprite;
    if (!drawable || !o.visible) return;
    const mesh = o as THREE.Mesh;
    if (mesh.userData.kinegraphBackground || (mesh.isMesh && isKinegraphMaterial(mesh.material))) return;
    o.visible = false;
    hidden.push(o);
  });
  const background = scene.background;
  scene.background = null;
  const size = renderer.getSize(new THREE.Vector2());
  const ratio = renderer.getPixelRatio();
  const target = renderer.getRenderTarget();
  try {
    renderer.setRenderTarget(null);
    renderer.setPixelRatio(factor);
    renderer.setSize(width, height, false);
    renderer.render(scene, camera);
    // read in the same task as the render: the drawing buffer is still there
    return renderer.domElement.toDataURL("image/png");
  } finally {
    for (const o of hidden) o.visible = true;
    scene.background = background;
    renderer.setPixelRatio(ratio);
    renderer.setSize(size.x, size.y, false);
    renderer.setRenderTarget(target);
    studio.viewport.requestRender();
  }
}
