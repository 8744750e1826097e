// The 3D view: the arm from the URDF (urdf-loader, OBJ meshes through three's
// OBJLoader), the scene objects of `hello`, the body-region phantoms, the
// planned tool path with its stop points, the target, contact forces, the
// push arrow and, in compare mode, a translucent second arm. Everything
// simulation-side lives under `root`, whose frame is the simulation's world
// frame (metres, Z up); root is turned so that Z shows up on screen (three.js
// draws Y up).
//
// The view is drawn when something changed (a state, the camera, a drag, a
// resize), not at every animation frame: in software GL (SwiftShader) a
// frame of a large canvas costs tens of milliseconds of CPU.

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { OBJLoader } from 'three/addons/loaders/OBJLoader.js';
import { CSS2DRenderer, CSS2DObject } from 'three/addons/renderers/CSS2DRenderer.js';
import URDFLoader from 'urdf-loader';
import { withToken } from './connection.js';

export const kGridSpacing_m = 0.1;
const kGridSize_m = 2.0;
export const kForceArrow_m_per_N = 0.01;
export const kMaxArrow_m = 0.6;
// Amber, as the supervisor badge in contact mode (red is for a limit exceeded).
const kContactTint = new THREE.Color(0.6, 0.3, 0.0);
// In software GL a frame costs about its pixel count: a large view draws at
// most this many pixels and is scaled up (0.8 of the resolution at 1600x1000).
const kSoftwarePixels = 500000;
const kArrowPool = 16;

// Colours of the view; the legend (main.js) shows the same ones.
export const kColors = {
  staticObject: 0x9a8468,
  dynamicObject: 0xe0902a,
  phantom: 0xb46ae0,
  phantomOver: 0xff1f1f,
  path: 0x40e070,
  target: 0x40e070,
  tool: 0xffe040,
  contactArrow: 0xff5030,
  estimateArrow: 0x30d0ff,
  pushArrow: 0xffd54a,
  compareArm: 0x6f8cff,
};

// How large a body region is drawn where its phantom is a contact sphere much
// larger than the body part (a nearly flat contact surface, e.g. the hand's
// 1 m sphere): an ellipsoid of about the part's size [m] (length, width,
// thickness along the contact normal), touching the sphere where the arm
// meets it. Display only; the physics is the sphere's.
const kRegionSize_m = {
  hand: [0.19, 0.09, 0.035],
  forearm: [0.26, 0.07, 0.07],
  upper_arm: [0.3, 0.1, 0.1],
  skull_forehead: [0.2, 0.16, 0.16],
  face: [0.2, 0.15, 0.1],
  neck: [0.12, 0.12, 0.12],
  back_shoulders: [0.45, 0.3, 0.12],
  chest: [0.35, 0.3, 0.15],
  abdomen: [0.3, 0.3, 0.15],
  pelvis: [0.35, 0.25, 0.15],
  thigh: [0.4, 0.16, 0.16],
  lower_leg: [0.4, 0.12, 0.12],
};
const kDefaultRegionSize_m = [0.15, 0.15, 0.06];

function vec(a) {
  return new THREE.Vector3(a[0], a[1], a[2]);
}

function makeManager() {
  const manager = new THREE.LoadingManager();
  manager.setURLModifier((url) => withToken(url));
  return manager;
}

// Software rasterisers (SwiftShader, llvmpipe) pay for multisampling on the
// CPU: antialiasing is worth it only on a GPU.
function softwareRenderer() {
  try {
    const gl = document.createElement('canvas').getContext('webgl2') ||
      document.createElement('canvas').getContext('webgl');
    if (!gl) return true;
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    const name = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
    const lose = gl.getExtension('WEBGL_lose_context');
    if (lose) lose.loseContext();
    return /swiftshader|llvmpipe|softpipe|software/i.test(String(name));
  } catch (e) {
    return true;
  }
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

function objectMesh(obj, manager, onLoaded) {
  const dynamic = !!obj.dynamic;
  const material = new THREE.MeshPhongMaterial({ color: dynamic ? kColors.dynamicObject : kColors.staticObject });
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
        onLoaded();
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

// An arrow drawn over everything: a force at a contact inside a table or a
// phantom stays visible.
function overlayArrow(color) {
  const arrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, color);
  arrow.traverse((o) => {
    if (o.material) {
      o.material.depthTest = false;
      o.material.depthWrite = false;
      o.material.transparent = true;
    }
    o.renderOrder = 10;
  });
  arrow.line.material.linewidth = 2;
  arrow.visible = false;
  return arrow;
}

export class Scene3D {
  constructor(host) {
    this.host = host;
    this.software = softwareRenderer();
    this.renderer = new THREE.WebGLRenderer({ antialias: !this.software });
    host.appendChild(this.renderer.domElement);
    this.canvas = this.renderer.domElement;
    // three.js restores a lost context itself; the view then needs drawing.
    this.canvas.addEventListener('webglcontextlost', () => console.warn('seabed: the WebGL context was lost'));
    this.canvas.addEventListener('webglcontextrestored', () => this.invalidate());
    document.addEventListener('visibilitychange', () => this.invalidate());
    // Names of the stop points and objects, as HTML over the canvas.
    this.labels = new CSS2DRenderer();
    this.labels.domElement.className = 'labels';
    host.appendChild(this.labels.domElement);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x2a2e35);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 50);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.zoomToCursor = true;
    this.controls.addEventListener('change', () => this.invalidate());
    this.resetCamera();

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
    this.phantomGroup = new THREE.Group();
    this.pathGroup = new THREE.Group();
    this.contactGroup = new THREE.Group();
    this.root.add(this.objectsGroup, this.phantomGroup, this.pathGroup, this.contactGroup);

    this.target = new THREE.Mesh(new THREE.SphereGeometry(0.012, 16, 8),
      new THREE.MeshBasicMaterial({ color: kColors.target }));
    this.target.visible = false;
    this.tool = new THREE.Mesh(new THREE.SphereGeometry(0.008, 16, 8),
      new THREE.MeshBasicMaterial({ color: kColors.tool }));
    this.tool.visible = false;
    this.root.add(this.target, this.tool);

    this.contactArrows = [];
    for (let i = 0; i < kArrowPool; ++i) {
      const arrow = overlayArrow(kColors.contactArrow);
      this.contactGroup.add(arrow);
      this.contactArrows.push(arrow);
    }
    this.estimateArrow = overlayArrow(kColors.estimateArrow);
    this.root.add(this.estimateArrow);
    this.pushArrow = overlayArrow(kColors.pushArrow);
    this.root.add(this.pushArrow);

    this.robot = null;
    this.compareRobot = null;
    this.robotUrl = null;
    this.ready = false;
    this.joints = [];
    this.objects = new Map();
    this.hello = null;
    this.phantoms = new Map(); // name -> {mesh, label, material, over}
    this.phantomKey = '';
    this.contactMode = false;
    this.frameCount = 0;
    this.beforeRender = [];
    this.dirty = true;
    this.lastRender = 0;
    this.lastTool = null;

    new ResizeObserver(() => this.resize()).observe(host);
    this.resize();
    this.renderer.setAnimationLoop(() => this.render());
  }

  invalidate() {
    this.dirty = true;
  }

  resetCamera() {
    // Looking at the arm's work space from the front-right, slightly above.
    this.camera.position.set(1.25, 0.95, 1.45);
    this.controls.target.set(0.25, 0.35, 0);
    this.controls.update();
    this.invalidate();
  }

  // Looks at the gripper (the tool point) from 45 cm, along the current view.
  focusTool() {
    if (!this.lastTool) return false;
    const at = this.root.localToWorld(this.lastTool.clone());
    const direction = this.camera.position.clone().sub(this.controls.target).normalize();
    this.controls.target.copy(at);
    this.camera.position.copy(at).addScaledVector(direction, 0.45);
    this.controls.update();
    this.invalidate();
    return true;
  }

  resize() {
    const w = Math.max(1, this.host.clientWidth);
    const h = Math.max(1, this.host.clientHeight);
    this.renderer.setPixelRatio(this.software ? Math.min(1, Math.sqrt(kSoftwarePixels / (w * h)))
      : window.devicePixelRatio);
    this.renderer.setSize(w, h, false);
    this.labels.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.invalidate();
  }

  // At least once a second even when nothing changed: a browser may drop a
  // canvas's picture (a hidden tab, a restored context).
  render() {
    let busy = false;
    for (const f of this.beforeRender) busy = f() || busy;
    const now = performance.now();
    if (!this.dirty && !busy && now - this.lastRender < 1000) return;
    this.dirty = false;
    this.lastRender = now;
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
        this.invalidate();
        resolve(robot);
      };
      manager.onError = (u) => reject(new Error(`could not load ${u.split('?')[0]}`));
      loader.load(url, (r) => { robot = r; }, undefined,
        (err) => reject(new Error(`could not load the robot ${url}: ${err.message || err}`)));
    });
    return this.robotPromise;
  }

  // A translucent copy of the arm, for the compare world's state. Drawn after
  // the opaque arm and without writing depth, so both stay visible.
  makeGhost(robot) {
    const ghost = robot.clone(true);
    const material = new THREE.MeshPhongMaterial({
      color: kColors.compareArm, transparent: true, opacity: 0.3, depthWrite: false,
    });
    ghost.traverse((c) => {
      if (c.isMesh) {
        c.material = material;
        c.renderOrder = 2;
      }
    });
    for (const joint of Object.values(ghost.joints)) joint.ignoreLimits = true;
    return ghost;
  }

  removeLabels(group) {
    // The labels' elements leave the page only with their own removal.
    group.traverse((o) => {
      if (o.isCSS2DObject) o.element.remove();
    });
    group.clear();
  }

  // The scene of a `hello`: joint names, objects, the planned path.
  setHello(hello) {
    this.hello = hello;
    this.joints = hello.joints || [];
    const manager = makeManager();
    this.removeLabels(this.objectsGroup);
    this.removeLabels(this.phantomGroup);
    this.objects.clear();
    this.phantoms.clear();
    this.phantomKey = '';
    for (const obj of hello.objects || []) {
      const mesh = objectMesh(obj, manager, () => this.invalidate());
      setPose(mesh, obj.p, obj.q);
      mesh.userData.label = this.label(obj.name);
      mesh.add(mesh.userData.label);
      mesh.userData.spec = obj;
      this.objectsGroup.add(mesh);
      this.objects.set(obj.name, mesh);
    }
    this.removeLabels(this.pathGroup);
    const path = hello.path || {};
    const points = (path.points || []).map(vec);
    this.pathPoints = points;
    if (points.length > 1) {
      const geometry = new THREE.BufferGeometry().setFromPoints(points);
      this.pathGroup.add(new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: kColors.path })));
    }
    for (const stop of path.stop_points || []) {
      const dot = new THREE.Mesh(new THREE.SphereGeometry(0.006, 12, 6),
        new THREE.MeshBasicMaterial({ color: 0xffffff }));
      dot.position.copy(vec(stop.position));
      dot.name = stop.name;
      const tolerance = new THREE.Mesh(new THREE.SphereGeometry(stop.tolerance_m, 24, 12),
        new THREE.MeshBasicMaterial({ color: kColors.path, transparent: true, opacity: 0.18, depthWrite: false }));
      tolerance.position.copy(dot.position);
      const label = this.label(`${stop.name} (±${(stop.tolerance_m * 1000).toFixed(0)} mm)`);
      label.position.copy(dot.position);
      this.pathGroup.add(dot, tolerance, label);
    }
    this.invalidate();
  }

  // Draws the objects that are body-region phantoms (phantoms[] of a state:
  // name, region, kind) as what they are: translucent, in a colour of their
  // own, at the body part's size, labelled where the arm meets them.
  setPhantoms(list) {
    const key = list.map((p) => `${p.name}:${p.region}`).join();
    if (key === this.phantomKey) return;
    this.phantomKey = key;
    this.removeLabels(this.phantomGroup);
    this.phantoms.clear();
    for (const ph of list) {
      const object = this.objects.get(ph.name);
      const spec = object && object.userData.spec;
      if (!spec) continue;
      const material = new THREE.MeshPhongMaterial({
        color: kColors.phantom, transparent: true, opacity: 0.5, depthWrite: false,
        emissive: new THREE.Color(0x301040),
      });
      const size = kRegionSize_m[ph.region] || kDefaultRegionSize_m;
      const centre = vec(spec.p);
      let visual;
      let labelAt;
      if (spec.shape === 'sphere' && spec.radius > 1.5 * Math.max(...size)) {
        // A contact sphere far larger than the body part: the part where the
        // planned path comes nearest to the sphere's surface.
        const towards = this.nearestPathDirection(centre, spec.radius);
        const contact = centre.clone().addScaledVector(towards, spec.radius);
        visual = new THREE.Mesh(new THREE.SphereGeometry(0.5, 32, 16), material);
        visual.scale.set(size[0], size[1], size[2]);
        visual.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), towards);
        visual.position.copy(contact).addScaledVector(towards, -size[2] / 2);
        labelAt = contact;
        object.visible = false; // the 1 m sphere through the table is no hand
        visual.userData.follows = null;
      } else {
        visual = object;
        visual.traverse((c) => {
          if (c.isMesh) c.material = material;
        });
        labelAt = null;
        object.userData.label.element.classList.add('hidden');
      }
      visual.renderOrder = 3;
      const label = this.label(ph.name, 'phantom');
      label.center.set(0.5, 1.6);
      if (labelAt) label.position.copy(labelAt);
      if (visual !== object) this.phantomGroup.add(visual);
      if (labelAt) this.phantomGroup.add(label);
      else object.add(label);
      if (visual !== object) object.userData.label.element.classList.add('hidden');
      this.phantoms.set(ph.name, { visual, label, material, over: false, region: ph.region });
    }
    this.invalidate();
  }

  // The unit vector from a sphere's centre towards the planned path's point
  // nearest to its surface (up when there is no path).
  nearestPathDirection(centre, radius) {
    let best = null;
    let bestDistance = Infinity;
    for (const p of this.pathPoints || []) {
      const d = p.distanceTo(centre) - radius;
      if (d < bestDistance && p.distanceTo(centre) > 1e-9) {
        bestDistance = d;
        best = p;
      }
    }
    return best ? best.clone().sub(centre).normalize() : new THREE.Vector3(0, 0, 1);
  }

  // A phantom turns red while its force is over its limit; the label says
  // the force against the limit.
  showPhantom(ph) {
    const entry = this.phantoms.get(ph.name);
    if (!entry) return;
    const over = !!(ph.alarm ?? ph.over_limit);
    if (over !== entry.over) {
      entry.over = over;
      entry.material.color.setHex(over ? kColors.phantomOver : kColors.phantom);
      entry.material.emissive.setHex(over ? 0x600000 : 0x301040);
      entry.material.opacity = over ? 0.8 : 0.5;
      entry.label.element.classList.toggle('over', over);
    }
    const text = Number.isFinite(ph.force_N)
      ? `${ph.name}: ${ph.force_N.toFixed(0)} N of ${ph.limit_N.toFixed(0)} N` +
        `${ph.over_limit ? ' — OVER THE LIMIT' : over ? ' — was over the limit' : ''}`
      : ph.name;
    if (entry.label.element.textContent !== text) entry.label.element.textContent = text;
  }

  label(text, cls = '') {
    const div = document.createElement('div');
    div.className = `label ${cls}`;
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
    this.invalidate();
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
    if (Array.isArray(frame.phantoms)) {
      this.setPhantoms(frame.phantoms);
      for (const ph of frame.phantoms) this.showPhantom(ph);
    }
    const ee = frame.ee || {};
    this.target.visible = !!ee.p_d;
    if (ee.p_d) this.target.position.copy(vec(ee.p_d));
    this.tool.visible = !!ee.p;
    if (ee.p) {
      this.tool.position.copy(vec(ee.p));
      this.lastTool = this.tool.position.clone();
    }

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

  // An arrow of the given length (at most kMaxArrow_m) along dir whose head
  // ends at `at`: a force arrow pointing at where it acts.
  placeArrow(arrow, at, dir, length) {
    const d = dir.clone().normalize();
    if (d.lengthSq() === 0 || !(length > 0)) {
      arrow.visible = false;
      return;
    }
    const l = Math.min(length, kMaxArrow_m);
    arrow.position.copy(at.clone().addScaledVector(d, -l));
    arrow.setDirection(d);
    arrow.setLength(l, Math.min(0.03, 0.3 * l), Math.min(0.018, 0.2 * l));
    arrow.visible = true;
  }

  // --- picking, for the push interaction and the tests ---

  // The URDF link under a canvas pixel: {link, point (scene coordinates)}.
  pick(clientX, clientY) {
    if (!this.robot) return null;
    // The pose of the newest frame, drawn or not yet.
    this.robot.updateMatrixWorld(true);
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
    return this.screenPoint(box.getCenter(new THREE.Vector3()));
  }

  // Where a point in scene coordinates shows on the page (CSS pixels).
  screenPoint(p) {
    const q = p.clone().project(this.camera);
    const rect = this.canvas.getBoundingClientRect();
    return {
      x: rect.left + (q.x + 1) / 2 * rect.width,
      y: rect.top + (1 - q.y) / 2 * rect.height,
    };
  }

  // A scene-coordinate vector in the simulation's world frame.
  toWorldFrame(v) {
    const inverse = this.root.quaternion.clone().invert();
    return v.clone().applyQuaternion(inverse);
  }
}
