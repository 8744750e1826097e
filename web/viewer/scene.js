// The 3D view: the arm from the URDF (urdf-loader, OBJ meshes through three's
// OBJLoader), the scene objects of `hello`, the planned tool path with its stop
// points, the target, contact forces, the push arrow and, in compare mode, a
// translucent second arm. Everything simulation-side lives under `root`, whose
// frame is the simulation's world frame (metres, Z up); root is turned so that
// Z shows up on screen (three.js draws Y up).

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { OBJLoader } from 'three/addons/loaders/OBJLoader.js';
import { CSS2DRenderer, CSS2DObject } from 'three/addons/renderers/CSS2DRenderer.js';
import URDFLoader from 'urdf-loader';
import { withToken } from './connection.js';

export const kGridSpacing_m = 0.1;
const kGridSize_m = 2.0;
export const kForceArrow_m_per_N = 0.01;
const kContactTint = new THREE.Color(0.55, 0.06, 0.02);
const kArrowPool = 16;

function vec(a) {
  return new THREE.Vector3(a[0], a[1], a[2]);
}

function makeManager() {
  const manager = new THREE.LoadingManager();
  manager.setURLModifier((url) => withToken(url));
  return manager;
}

// Meshes of the URDF are OBJ files; each visual takes the URDF's <material>.
function loadObjMesh(path, manager, material, done) {
  new OBJLoader(manager).load(
    path,
    (group) => {
      group.traverse((child) => {
        if (child.isMesh) child.material = material;
      });
      done(group);
    },
    undefined,
    (err) => done(null, err));
}

function objectMesh(obj, manager) {
  const dynamic = !!obj.dynamic;
  const material = new THREE.MeshPhongMaterial({
    color: dynamic ? 0xe0902a : 0x9a8468,
    transparent: !!obj.phantom,
    opacity: obj.phantom ? 0.35 : 1,
  });
  let geometry = null;
  switch (obj.shape) {
    case 'box':
      geometry = new THREE.BoxGeometry(obj.size[0], obj.size[1], obj.size[2]);
      break;
    case 'sphere':
      geometry = new THREE.SphereGeometry(obj.radius, 32, 16);
      break;
    case 'cylinder':
      // three's cylinder runs along Y; the protocol's along Z.
      geometry = new THREE.CylinderGeometry(obj.radius, obj.radius, obj.length, 32);
      geometry.rotateX(Math.PI / 2);
      break;
    case 'mesh': {
      const holder = new THREE.Group();
      holder.name = obj.name;
      // The server hands out meshes under assets/robots only; others come
      // without a URL and show as their name alone.
      if (!obj.mesh_url) return holder;
      new OBJLoader(manager).load(obj.mesh_url, (group) => {
        group.traverse((child) => {
          if (child.isMesh) child.material = material;
        });
        const s = obj.mesh_scale;
        if (Array.isArray(s)) group.scale.set(s[0], s[1], s[2]);
        else if (typeof s === 'number') group.scale.setScalar(s);
        holder.add(group);
      });
      return holder;
    }
    default:
      console.warn(`seabed: object ${obj.name} has an unknown shape "${obj.shape}"`);
      return new THREE.Group();
  }
  const mesh = new THREE.Mesh(geometry, material);
  mesh.name = obj.name;
  return mesh;
}

function setPose(object3d, p, q) {
  if (p) object3d.position.set(p[0], p[1], p[2]);
  if (q) object3d.quaternion.set(q[0], q[1], q[2], q[3]);
}

export class Scene3D {
  constructor(host) {
    this.host = host;
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    host.appendChild(this.renderer.domElement);
    this.canvas = this.renderer.domElement;
    // Names of the stop points and objects, as HTML over the canvas.
    this.labels = new CSS2DRenderer();
    this.labels.domElement.className = 'labels';
    host.appendChild(this.labels.domElement);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x2a2e35);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 50);
    // Looking at the arm's work space from the front-right, slightly above.
    this.camera.position.set(1.25, 0.95, 1.45);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.target.set(0.25, 0.35, 0);
    this.controls.update();

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    sun.position.set(2, 4, 3);
    this.scene.add(sun);

    const grid = new THREE.GridHelper(kGridSize_m, Math.round(kGridSize_m / kGridSpacing_m), 0x8090a0, 0x4a5058);
    grid.position.y = -0.001; // just under tables standing on the floor
    this.scene.add(grid);

    this.root = new THREE.Group();
    this.root.rotation.x = -Math.PI / 2;
    this.scene.add(this.root);
    this.root.add(new THREE.AxesHelper(0.15));

    this.objectsGroup = new THREE.Group();
    this.pathGroup = new THREE.Group();
    this.contactGroup = new THREE.Group();
    this.root.add(this.objectsGroup, this.pathGroup, this.contactGroup);

    this.target = new THREE.Mesh(new THREE.SphereGeometry(0.012, 16, 8),
      new THREE.MeshBasicMaterial({ color: 0x40e070 }));
    this.target.visible = false;
    this.tool = new THREE.Mesh(new THREE.SphereGeometry(0.008, 16, 8),
      new THREE.MeshBasicMaterial({ color: 0xffe040 }));
    this.tool.visible = false;
    this.root.add(this.target, this.tool);

    this.contactArrows = [];
    for (let i = 0; i < kArrowPool; ++i) {
      const arrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, 0xff5030);
      arrow.visible = false;
      this.contactGroup.add(arrow);
      this.contactArrows.push(arrow);
    }
    this.estimateArrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, 0x30d0ff);
    this.estimateArrow.visible = false;
    this.root.add(this.estimateArrow);
    this.pushArrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, 0xffd54a);
    this.pushArrow.visible = false;
    this.root.add(this.pushArrow);

    this.robot = null;
    this.compareRobot = null;
    this.robotUrl = null;
    this.ready = false;
    this.joints = [];
    this.objects = new Map();
    this.contactMode = false;
    this.frameCount = 0;
    this.beforeRender = [];

    new ResizeObserver(() => this.resize()).observe(host);
    this.resize();
    this.renderer.setAnimationLoop(() => this.render());
  }

  resize() {
    const w = Math.max(1, this.host.clientWidth);
    const h = Math.max(1, this.host.clientHeight);
    this.renderer.setSize(w, h, false);
    this.labels.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  render() {
    for (const f of this.beforeRender) f();
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
    this.labels.render(this.scene, this.camera);
    if (this.ready) this.frameCount++;
  }

  // Loads the arm once per robot URL; resolves when its meshes are in.
  loadRobot(url) {
    if (url === this.robotUrl) return this.robotPromise;
    this.robotUrl = url;
    this.ready = false;
    if (this.robot) this.root.remove(this.robot);
    if (this.compareRobot) this.root.remove(this.compareRobot);
    this.robot = null;
    this.compareRobot = null;
    this.robotPromise = new Promise((resolve, reject) => {
      const manager = makeManager();
      const loader = new URDFLoader(manager);
      loader.loadMeshCb = loadObjMesh;
      let robot = null;
      manager.onLoad = () => {
        if (!robot) return;
        for (const joint of Object.values(robot.joints)) joint.ignoreLimits = true;
        this.robot = robot;
        this.robotMaterials = new Set();
        robot.traverse((c) => {
          if (c.isMesh) this.robotMaterials.add(c.material);
        });
        this.root.add(robot);
        this.compareRobot = this.makeGhost(robot);
        this.compareRobot.visible = false;
        this.root.add(this.compareRobot);
        this.ready = true;
        resolve(robot);
      };
      manager.onError = (u) => reject(new Error(`could not load ${u}`));
      loader.load(url, (r) => { robot = r; }, undefined,
        (err) => reject(new Error(`could not load the robot ${url}: ${err.message || err}`)));
    });
    return this.robotPromise;
  }

  // A translucent copy of the arm, for the compare world's state.
  makeGhost(robot) {
    const ghost = robot.clone(true);
    const material = new THREE.MeshPhongMaterial({
      color: 0x6f8cff, transparent: true, opacity: 0.35, depthWrite: false,
    });
    ghost.traverse((c) => {
      if (c.isMesh) c.material = material;
    });
    for (const joint of Object.values(ghost.joints)) joint.ignoreLimits = true;
    return ghost;
  }

  // The scene of a `hello`: joint names, objects, the planned path.
  setHello(hello) {
    this.joints = hello.joints || [];
    const manager = makeManager();
    // The labels' elements leave the page only with their own removal.
    this.objectsGroup.traverse((o) => {
      if (o.isCSS2DObject) o.element.remove();
    });
    this.objectsGroup.clear();
    this.objects.clear();
    for (const obj of hello.objects || []) {
      const mesh = objectMesh(obj, manager);
      setPose(mesh, obj.p, obj.q);
      mesh.add(this.label(obj.name));
      this.objectsGroup.add(mesh);
      this.objects.set(obj.name, mesh);
    }
    this.pathGroup.clear();
    const path = hello.path || {};
    const points = (path.points || []).map(vec);
    if (points.length > 1) {
      const geometry = new THREE.BufferGeometry().setFromPoints(points);
      this.pathGroup.add(new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0x40e070 })));
    }
    for (const stop of path.stop_points || []) {
      const dot = new THREE.Mesh(new THREE.SphereGeometry(0.006, 12, 6),
        new THREE.MeshBasicMaterial({ color: 0xffffff }));
      dot.position.copy(vec(stop.position));
      dot.name = stop.name;
      const tolerance = new THREE.Mesh(new THREE.SphereGeometry(stop.tolerance_m, 24, 12),
        new THREE.MeshBasicMaterial({ color: 0x40e070, transparent: true, opacity: 0.18, depthWrite: false }));
      tolerance.position.copy(dot.position);
      const label = this.label(`${stop.name} (±${(stop.tolerance_m * 1000).toFixed(0)} mm)`);
      label.position.copy(dot.position);
      this.pathGroup.add(dot, tolerance, label);
    }
  }

  label(text) {
    const div = document.createElement('div');
    div.className = 'label';
    div.textContent = text;
    const label = new CSS2DObject(div);
    label.center.set(-0.1, 1.2);
    return label;
  }

  setJoints(robot, q) {
    if (!robot || !q) return;
    for (let i = 0; i < this.joints.length && i < q.length; ++i) {
      robot.setJointValue(this.joints[i], q[i]);
    }
  }

  setContactMode(on) {
    if (on === this.contactMode || !this.robotMaterials) return;
    this.contactMode = on;
    for (const m of this.robotMaterials) {
      if (m.emissive) m.emissive.copy(on ? kContactTint : new THREE.Color(0, 0, 0));
    }
  }

  // One frame: a `state` message, or a replayed row in the same shape.
  update(frame) {
    this.setJoints(this.robot, frame.q);
    this.setContactMode(!!frame.contact_mode);
    const compare = frame.compare;
    if (this.compareRobot) {
      this.compareRobot.visible = !!(compare && compare.q);
      if (compare && compare.q) this.setJoints(this.compareRobot, compare.q);
    }
    for (const o of frame.objects || []) {
      const mesh = this.objects.get(o.name);
      if (mesh) setPose(mesh, o.p, o.q);
    }
    const ee = frame.ee || {};
    this.target.visible = !!ee.p_d;
    if (ee.p_d) this.target.position.copy(vec(ee.p_d));
    this.tool.visible = !!ee.p;
    if (ee.p) this.tool.position.copy(vec(ee.p));

    const contacts = frame.contacts || [];
    this.contactArrows.forEach((arrow, i) => {
      const c = contacts[i];
      if (!c || !(c.f > 0)) {
        arrow.visible = false;
        return;
      }
      this.placeArrow(arrow, vec(c.p), vec(c.n), c.f * kForceArrow_m_per_N);
    });
    const f = frame.f_ext_hat;
    if (ee.p && f && Math.hypot(...f) > 0.2) {
      const fv = vec(f);
      this.placeArrow(this.estimateArrow, vec(ee.p), fv, fv.length() * kForceArrow_m_per_N);
    } else {
      this.estimateArrow.visible = false;
    }
  }

  // An arrow of the given length along dir whose head ends at `at`: a force
  // arrow pointing at where it acts stays outside the body it pushes.
  placeArrow(arrow, at, dir, length) {
    const d = dir.clone().normalize();
    if (d.lengthSq() === 0 || !(length > 0)) {
      arrow.visible = false;
      return;
    }
    arrow.position.copy(at.clone().addScaledVector(d, -length));
    arrow.setDirection(d);
    arrow.setLength(length, Math.min(0.03, 0.3 * length), Math.min(0.018, 0.2 * length));
    arrow.visible = true;
  }

  // --- picking, for the push interaction and the tests ---

  // The URDF link under a canvas pixel: {link, point (scene coordinates)}.
  pick(clientX, clientY) {
    if (!this.robot) return null;
    const rect = this.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(
      ((clientX - rect.left) / rect.width) * 2 - 1,
      -((clientY - rect.top) / rect.height) * 2 + 1);
    const raycaster = new THREE.Raycaster();
    raycaster.setFromCamera(ndc, this.camera);
    const hits = raycaster.intersectObject(this.robot, true);
    for (const hit of hits) {
      let o = hit.object;
      while (o && !o.isURDFLink) o = o.parent;
      if (o) return { link: o, point: hit.point.clone() };
    }
    return null;
  }

  // Where the middle of a link's own visual shows on the page (CSS pixels).
  linkScreenPoint(name) {
    const link = this.robot && this.robot.links[name];
    if (!link) return null;
    const box = new THREE.Box3();
    for (const c of link.children) {
      if (c.isURDFVisual) box.expandByObject(c);
    }
    if (box.isEmpty()) return null;
    const p = box.getCenter(new THREE.Vector3()).project(this.camera);
    const rect = this.canvas.getBoundingClientRect();
    return {
      x: rect.left + (p.x + 1) / 2 * rect.width,
      y: rect.top + (1 - p.y) / 2 * rect.height,
    };
  }

  // A scene-coordinate vector in the simulation's world frame.
  toWorldFrame(v) {
    const inverse = this.root.quaternion.clone().invert();
    return v.clone().applyQuaternion(inverse);
  }
}
