// The arm in 3D: the URDF (from /robot_description) parsed by urdf-loader into three.js objects,
// its joints driven by /joint_states. The PUMA 560 URDF has no <visual>: each link is drawn as a
// rod from its frame to its child joints' origins, with a sphere at every joint, so that any URDF
// without meshes still shows its kinematic chain. Nothing is fetched: a mesh a URDF names is not
// loaded.
import * as THREE from "three";
import URDFLoader from "urdf-loader";

const rodMaterial = new THREE.MeshStandardMaterial({ color: 0x4f8fd6, metalness: 0.2, roughness: 0.5 });
const jointMaterial = new THREE.MeshStandardMaterial({ color: 0xe0a040, metalness: 0.1, roughness: 0.6 });
const flangeMaterial = new THREE.MeshStandardMaterial({ color: 0xd04a4a });

export class ArmView {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: false });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 1.5));
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x15181d);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 100);
    this.camera.position.set(1.25, 1.0, 1.45);
    this.camera.lookAt(0.25, 0.1, 0);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x303040, 1.4));
    const sun = new THREE.DirectionalLight(0xffffff, 1.2);
    sun.position.set(2, 4, 3);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(2, 20, 0x3a4350, 0x262c35);
    this.scene.add(grid);
    // ROS frames are z-up; three.js is y-up.
    this.world = new THREE.Group();
    this.world.rotation.x = -Math.PI / 2;
    this.scene.add(this.world);
    this.world.add(new THREE.AxesHelper(0.2));
    this.robot = null;
    this.urdf = null;
    this.pending = null; // {stamp, names, positions}: the newest joint state, applied at the next frame
    this.rendered = null; // {stamp, angles}: what the last frame drew
    this.frames = 0;
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    // At most 20 frames a second: enough to follow the arm, and a software renderer (a machine
    // without a GPU) costs CPU.
    let last = 0;
    const loop = (now) => {
      if (now - last >= 50) {
        last = now;
        this.frame();
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  resize() {
    const w = this.container.clientWidth || 640, h = this.container.clientHeight || 480;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  setUrdf(text) {
    if (text === this.urdf) return;
    this.urdf = text;
    if (this.robot) this.world.remove(this.robot);
    const loader = new URDFLoader();
    loader.parseCollision = false;
    loader.loadMeshCb = (path, manager, done) => done(null, new Error(`meshes are not loaded (${path})`));
    const robot = loader.parse(text);
    for (const joint of Object.values(robot.joints)) {
      joint.ignoreLimits = true; // draw the state as it is, limits or not
      joint.setJointValue(0); // records the joint's origin (origQuaternion)
    }
    for (const joint of Object.values(robot.joints)) {
      const parent = joint.parent;
      const sphere = new THREE.Mesh(new THREE.SphereGeometry(0.035, 20, 12), jointMaterial);
      joint.add(sphere);
      const length = joint.position.length();
      if (parent && length > 1e-4) {
        const rod = new THREE.Mesh(new THREE.CylinderGeometry(0.025, 0.025, length, 16), rodMaterial);
        rod.position.copy(joint.position).multiplyScalar(0.5);
        rod.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), joint.position.clone().normalize());
        parent.add(rod);
      }
    }
    // The last link: a marker at its frame (the flange).
    const links = Object.values(robot.links);
    if (links.length > 0) {
      const tip = links[links.length - 1];
      const marker = new THREE.Mesh(new THREE.SphereGeometry(0.03, 16, 10), flangeMaterial);
      tip.add(marker);
      tip.add(new THREE.AxesHelper(0.1));
    }
    this.robot = robot;
    this.world.add(robot);
    this.dirty = true;
  }

  setJointState(stamp, names, positions) {
    this.pending = { stamp, names, positions };
  }

  // The angle of every movable joint as the scene holds it: the rotation of the joint's object
  // relative to its origin, about its axis (read from the three.js transform, not from the value
  // that was set).
  sceneAngles() {
    const out = {};
    if (!this.robot) return out;
    const rel = new THREE.Quaternion();
    for (const [name, joint] of Object.entries(this.robot.joints)) {
      if (joint.jointType !== "revolute" && joint.jointType !== "continuous") continue;
      rel.copy(joint.origQuaternion).invert().multiply(joint.quaternion);
      const s = rel.x * joint.axis.x + rel.y * joint.axis.y + rel.z * joint.axis.z;
      let a = 2 * Math.atan2(s, rel.w);
      if (a > Math.PI) a -= 2 * Math.PI;
      if (a < -Math.PI) a += 2 * Math.PI;
      out[name] = a;
    }
    return out;
  }

  frame() {
    // Drawn when something changed (a joint state, a resize): a software renderer costs CPU.
    if (!this.robot && !this.dirty) return;
    if (this.robot && this.pending) {
      const { stamp, names, positions } = this.pending;
      this.pending = null;
      for (let i = 0; i < names.length; ++i) this.robot.setJointValue(names[i], positions[i]);
      this.robot.updateMatrixWorld(true);
      this.renderer.render(this.scene, this.camera);
      this.rendered = { stamp, angles: this.sceneAngles(), drawnAtMs: performance.timeOrigin + performance.now() };
      ++this.frames;
      this.dirty = false;
      return;
    }
    if (this.dirty) this.renderer.render(this.scene, this.camera);
    this.dirty = false;
  }
}
