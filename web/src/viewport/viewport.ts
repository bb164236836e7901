/**
 * The viewport: a three.js scene in kinegraph's own coordinates (Z-up, scene units),
 * showing the server's scene.glb. The glb's Z-up→Y-up root rotation is undone on load,
 * so world coordinates here are the document's. Renders on demand (a 2-core machine
 * runs several browsers), orbit/pan/zoom with OrbitControls, a grid in the XY plane and
 * axes, click picking, selection boxes, and frame-selected.
 */
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import type { MaterialFactory, Viewport } from "../studio";
import type { CameraState } from "../collab/presence";
import { FilmMixer } from "./film";

const Z_UP_ROOT = "kinegraph_z_up";

export interface ViewportHost extends Viewport {
  element: HTMLElement;
  controls: OrbitControls;
  content: THREE.Group;
  /** loads the glb at `url`; resolves to false when a newer load superseded it */
  load(url: string): Promise<boolean>;
  /** the document node a three object belongs to (the outermost instance node above it) */
  pick(clientX: number, clientY: number): string | null;
  frame(ids: string[]): void;
  cameraState(): CameraState;
  setCameraState(state: CameraState): void;
  setBackground(top: THREE.Color, bottom: THREE.Color): void;
  /** outlines: node id → colour (the local selection and others' selections) */
  setOutlines(outlines: Map<string, string[]>): void;
  setTime(seconds: number): void;
  /** puts the view at the loaded scene's camera (the document's camera node); false without one */
  lookThroughSceneCamera(): boolean;
  isNode: (name: string) => boolean;
  /** while held (a gizmo drag), scene loads wait, so the dragged object stays put */
  setHold(hold: boolean): void;
  /** true while a gizmo is hovered or dragged (the gizmo module sets it) */
  gizmoActive: () => boolean;
}

export function createViewport(element: HTMLElement, isNode: (name: string) => boolean,
  nodeKind: (id: string) => string | undefined): ViewportHost {
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  element.appendChild(renderer.domElement);
  renderer.domElement.setAttribute("role", "img");
  renderer.domElement.setAttribute("aria-label", "3D viewport");
  renderer.domElement.tabIndex = 0;

  const scene = new THREE.Scene();
  THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 2000);
  camera.up.set(0, 0, 1);
  camera.position.set(6, -8, 5);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(0, 0, 0.5);
  controls.update();

  // fallback lights; the glb's own lights (KHR_lights_punctual) add to them
  const studioLights = new THREE.Group();
  studioLights.add(new THREE.HemisphereLight(0xffffff, 0x808080, 1.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(3, -4, 8);
  studioLights.add(sun);
  scene.add(studioLights);

  const helpers = new THREE.Group();
  const grid = new THREE.GridHelper(20, 20, 0x888888, 0xcccccc);
  grid.rotation.x = Math.PI / 2; // GridHelper lies in XZ; kinegraph's ground is XY
  helpers.add(grid, new THREE.AxesHelper(1.5));
  scene.add(helpers);

  const content = new THREE.Group();
  content.name = "kinegraph-content";
  scene.add(content);
  const overlay = new THREE.Group();
  overlay.name = "overlay";
  scene.add(overlay);
  const outlineGroup = new THREE.Group();
  scene.add(outlineGroup);

  let mixer: THREE.AnimationMixer | null = null;
  let clips: THREE.AnimationClip[] = [];
  let sceneCameras: THREE.Camera[] = [];
  let factory: MaterialFactory | null = null;
  let loadSerial = 0;
  let framedOnce = false;
  let time = 0;
  let outlines = new Map<string, string[]>();
  const loader = new GLTFLoader();

  let pending = false;
  function requestRender() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => {
      pending = false;
      for (const child of outlineGroup.children) (child as THREE.BoxHelper).update();
      renderer.render(scene, camera);
    });
  }
  controls.addEventListener("change", requestRender);

  function resize() {
    const w = Math.max(1, element.clientWidth);
    const h = Math.max(1, element.clientHeight);
    renderer.setSize(w, h, false);
    renderer.domElement.style.width = "100%";
    renderer.domElement.style.height = "100%";
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    requestRender();
  }
  new ResizeObserver(resize).observe(element);

  function nodeIdOf(object: THREE.Object3D | null): string | undefined {
    for (let o = object; o; o = o.parent) if (isNode(o.name)) return o.name;
    return undefined;
  }

  function applyMaterials() {
    content.traverse((o) => {
      const mesh = o as THREE.Mesh;
      if (!mesh.isMesh) return;
      const source = (mesh.userData.sourceMaterial ??= mesh.material) as THREE.Material;
      mesh.material = factory ? factory(source, mesh, nodeIdOf(mesh)) : source;
    });
  }

  function nodeObject(id: string): THREE.Object3D | undefined {
    return content.getObjectByName(id);
  }

  function rebuildOutlines() {
    for (const child of [...outlineGroup.children]) {
      outlineGroup.remove(child);
      (child as THREE.BoxHelper).geometry.dispose();
    }
    for (const [id, colors] of outlines) {
      const object = nodeObject(id);
      if (!object) continue;
      colors.forEach((color, i) => {
        const box = new THREE.BoxHelper(object, new THREE.Color(color));
        box.scale.setScalar(1 + 0.02 * i); // several users on one node: nested boxes
        (box.material as THREE.LineBasicMaterial).depthTest = false;
        box.renderOrder = 10;
        outlineGroup.add(box);
      });
    }
    requestRender();
  }

  let held: Promise<void> | null = null;
  let release: (() => void) | null = null;
  function setHold(hold: boolean) {
    if (hold && !held) held = new Promise((resolve) => { release = resolve; });
    if (!hold && release) { release(); held = null; release = null; }
  }

  async function load(url: string): Promise<boolean> {
    const serial = ++loadSerial;
    const gltf = await loader.loadAsync(url);
    while (held) await held;
    if (serial !== loadSerial) return false;
    const root = gltf.scene;
    const zUp = root.getObjectByName(Z_UP_ROOT);
    if (zUp) zUp.quaternion.identity(); // back to kinegraph's Z-up world
    content.clear();
    content.add(root);
    sceneCameras = gltf.cameras;
    // the file's lights replace the fallback ones; its ambient light rides in the extras
    const extras = (root.userData.kinegraph ?? {}) as { ambient_light?: { color: number[]; intensity: number }[] };
    for (const a of extras.ambient_light ?? []) {
      root.add(new THREE.AmbientLight(new THREE.Color(...(a.color as [number, number, number])), a.intensity));
    }
    let lit = false;
    root.traverse((o) => { if ((o as THREE.Light).isLight) lit = true; });
    studioLights.visible = !lit;
    mixer?.stopAllAction();
    clips = gltf.animations;
    const filmMixer = clips.length ? new FilmMixer(root) : null;
    if (filmMixer) {
      filmMixer.playFilm(clips.find((c) => c.name === "film") ?? clips[0]!);
      filmMixer.setTime(time);
    }
    mixer = filmMixer;
    applyMaterials();
    rebuildOutlines();
    if (!framedOnce) {
      framedOnce = true; // the first view: the document's camera, as `kinegraph render` sees it
      if (!lookThroughSceneCamera()) frame([]);
    }
    requestRender();
    return true;
  }

  const raycaster = new THREE.Raycaster();
  function pick(clientX: number, clientY: number): string | null {
    const rect = renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    raycaster.setFromCamera(ndc, camera);
    const hits = raycaster.intersectObject(content, true).filter((h) => (h.object as THREE.Mesh).isMesh && h.object.visible);
    if (!hits.length) return null;
    // the nearest node, unless an instance node shows it: then the outermost instance
    let chosen: string | null = null;
    for (let o: THREE.Object3D | null = hits[0].object; o; o = o.parent) {
      if (!isNode(o.name)) continue;
      if (chosen === null || nodeKind(o.name) === "instance") chosen = o.name;
    }
    return chosen;
  }

  function frame(ids: string[]) {
    const box = new THREE.Box3();
    const objects = ids.length ? ids.map(nodeObject).filter((o): o is THREE.Object3D => !!o) : [content];
    for (const o of objects) box.expandByObject(o);
    if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, 0), new THREE.Vector3(1, 1, 1));
    const center = box.getCenter(new THREE.Vector3());
    const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 0.1);
    const distance = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov) / 2);
    const direction = camera.position.clone().sub(controls.target).normalize();
    controls.target.copy(center);
    camera.position.copy(center).addScaledVector(direction, distance);
    camera.near = Math.max(distance / 1000, 0.01);
    camera.far = distance * 100;
    camera.updateProjectionMatrix();
    controls.update();
    requestRender();
  }

  function cameraState(): CameraState {
    return { position: camera.position.toArray(), target: controls.target.toArray(), up: camera.up.toArray(), fov: camera.fov };
  }

  function setCameraState(s: CameraState) {
    camera.position.fromArray(s.position);
    controls.target.fromArray(s.target);
    // the view keeps Z up (OrbitControls fixes its up axis when made); `up` is informative
    if (s.fov !== camera.fov) {
      camera.fov = s.fov;
      camera.updateProjectionMatrix();
    }
    camera.lookAt(controls.target);
    controls.update();
    requestRender();
  }

  function lookThroughSceneCamera(): boolean {
    const source = sceneCameras[0] as THREE.PerspectiveCamera | undefined;
    if (!source) return false;
    source.updateWorldMatrix(true, false);
    const position = source.getWorldPosition(new THREE.Vector3());
    const forward = source.getWorldDirection(new THREE.Vector3());
    if (Math.abs(forward.z) > 0.9999) forward.set(1e-3, 0, Math.sign(forward.z)).normalize(); // lookAt needs a side
    const center = new THREE.Box3().setFromObject(content).getCenter(new THREE.Vector3());
    const distance = Math.max(center.sub(position).dot(forward), 0.5);
    setCameraState({
      position: position.toArray(), target: position.clone().addScaledVector(forward, distance).toArray(),
      up: [0, 0, 1], fov: source.isPerspectiveCamera ? source.fov : camera.fov,
    });
    return true;
  }

  function setBackground(top: THREE.Color, bottom: THREE.Color) {
    const canvas = document.createElement("canvas");
    canvas.width = 2;
    canvas.height = 256;
    const ctx = canvas.getContext("2d") as CanvasRenderingContext2D;
    const gradient = ctx.createLinearGradient(0, 0, 0, 256);
    gradient.addColorStop(0, `#${top.getHexString()}`);
    gradient.addColorStop(1, `#${bottom.getHexString()}`);
    ctx.fillStyle = gradient;
    ctx.fillRect(0, 0, 2, 256);
    const old = scene.background;
    const texture = new THREE.CanvasTexture(canvas);
    texture.colorSpace = THREE.SRGBColorSpace;
    scene.background = texture;
    if (old instanceof THREE.Texture) old.dispose();
    requestRender();
  }
  setBackground(new THREE.Color(0xf4f5f7), new THREE.Color(0xdfe3e8));

  resize();
  return {
    element, scene, camera, renderer, overlay, controls, content, isNode,
    mixer: () => mixer,
    clips: () => clips,
    nodeObject,
    requestRender,
    setMaterialFactory(fn) {
      factory = fn;
      applyMaterials();
      requestRender();
    },
    load, pick, frame, cameraState, setCameraState, setBackground, setHold, lookThroughSceneCamera,
    gizmoActive: () => false,
    setOutlines(next) {
      outlines = next;
      rebuildOutlines();
    },
    setTime(seconds) {
      time = seconds;
      if (mixer) {
        mixer.setTime(seconds);
        rebuildOutlines();
      }
    },
  };
}
