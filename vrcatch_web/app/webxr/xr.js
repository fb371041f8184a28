// The WebXR page: the KR6 (urdf-loader), the ball, the launch point and the desktop view's
// hand (merged with the gripper) drawn from the loop's frames; the operator's controller grip
// pose or hand-tracking wrist sent back at the display rate, and the controller or hand drawn
// where it is in this frame.  Protocol and checks: vrcatch_web/inputs/webxr.py and
// app/xr_server.py.
//
// URL parameters: token=T (the app's token, when it has one); emulate=quest3 (or quest2,
// quest-pro; with -hands, quest3-hands, its tracked hands) loads IWER (Meta's WebXR emulation
// runtime, vendored) in place of a headset, for the tests, the latency benchmark and a try-out
// on a desktop; transport=message
// takes the loop's frames as messages from the socket's worker, not from the shared buffer;
// rate=HZ asks the headset for that display rate (one of its session's supportedFrameRates);
// clock=window keeps an emulated headset's frames on the window's requestAnimationFrame.
import * as THREE from 'three';
import URDFLoader from 'urdf-loader';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';
import { XRControllerModelFactory } from 'three/examples/jsm/webxr/XRControllerModelFactory.js';
import { XRHandModelFactory } from 'three/examples/jsm/webxr/XRHandModelFactory.js';

const params = new URLSearchParams(location.search);
const statusEl = document.getElementById('status');
const vrButton = document.getElementById('enter-vr');
const arButton = document.getElementById('enter-ar');
const placeButton = document.getElementById('place');

// what tests and the benchmark read (window.vrcatch): counters and the newest state
const state = {
  connected: false, config: null, frame: null, framesReceived: 0, framesApplied: 0,
  posesSent: 0, errors: [], session: '', robotLoaded: false, lastSent: null, notice: '',
  handLoaded: false, applied: null, // the frame the scene was last drawn from
  rtt: [], probe: null, latency: [], hops: [], device: null,
  // false: the frame callbacks skip drawing (the latency benchmark's measure of what the
  // drawing itself costs, SwiftShader on the CPU in headless Chromium)
  render: true,
};
// ms since the epoch on this page's clock (the app's trace stamps are on the same machine's)
const epochNow = () => performance.timeOrigin + performance.now();
window.vrcatch = state;

// ------------------------------------------------------------------ emulation (IWER)
// the headsets emulate= names, as IWER's device configurations
const EMULATED = { quest3: 'metaQuest3', quest2: 'metaQuest2', 'quest-pro': 'metaQuestPro' };
const emulate = params.get('emulate');
if (emulate) {
  const hands = emulate.endsWith('-hands');
  const headset = hands ? emulate.slice(0, -'-hands'.length) : emulate;
  if (Object.hasOwn(EMULATED, headset)) {
    const iwer = await import('iwer');
    const device = new iwer.XRDevice(iwer[EMULATED[headset]]);
    device.installRuntime({ forceInstall: true }); // Chromium's own navigator.xr has no device
    if (hands) device.primaryInputMode = 'hand';
    state.device = device;
  } else { // refused: said in the status line, and nothing is emulated
    const names = Object.keys(EMULATED).join(', ');
    state.notice = `emulate=${emulate} is not a headset this page emulates (${names}; `
      + 'add -hands for its tracked hands)';
    state.errors.push(state.notice);
  }
}

// ------------------------------------------------------------------ the emulated display clock
// A headset's XR frames come from its own compositor at its display rate (a Quest 3 offers 72,
// 80, 90 and 120 Hz through XRSession.updateTargetFrameRate).  IWER has no clock of its own: it
// drives its XR frames from the window's requestAnimationFrame, which headless Chromium runs at
// 60 Hz, a rate no Quest has, and its updateTargetFrameRate only changes the number the session
// reports.  So an emulated headset's frames come from a timer at the rate its session reports,
// on a grid of that period: a frame that runs past the next slot is followed at the one after,
// as a display's vsync would.  clock=window keeps Chromium's own (docs/webxr.md, "At the
// headset's frame rate").  Without emulate= the browser's frames are the headset's, untouched.
let xrSession = null; // the immersive session, once entered
// the first slot of the grid origin + k * period after both `now` and the `last` frame's slot
function nextSlot(origin, period, now, last) {
  return origin + (Math.floor((Math.max(now, last) - origin) / period) + 1) * period;
}
// what the clock did: its rate and grid (origin, period ms), the slot of the frame now running
const clock = {
  source: 'window', rate: null, origin: null, period: null, slot: null, frames: 0, missedSlots: 0,
};
state.clock = clock;
if (state.device && params.get('clock') !== 'window') {
  clock.source = 'device';
  let callbacks = new Map();
  let nextHandle = 1;
  let timer = null;
  let origin = 0; // the grid: slots at origin + k * period
  let period = 0;
  let slot = -Infinity; // the slot the pending timer (or the last frame) is for
  const rate = () => (xrSession !== null
    ? xrSession.frameRate : state.device.internalNominalFrameRate);
  const fire = () => {
    timer = null;
    const now = performance.now();
    clock.missedSlots += Math.max(0, Math.floor((now - slot) / period));
    clock.frames += 1;
    clock.slot = slot;
    const due = callbacks;
    callbacks = new Map();
    for (const callback of due.values()) {
      try {
        callback(now);
      } catch (error) {
        console.error(error);
      }
    }
  };
  const schedule = () => {
    if (timer !== null) return;
    const now = performance.now();
    if (rate() !== clock.rate) { // a new rate: its grid starts from this frame
      clock.rate = rate();
      period = 1000 / clock.rate;
      origin = Number.isFinite(slot) ? slot : now;
      clock.origin = origin;
      clock.period = period;
    }
    slot = nextSlot(origin, period, now, slot);
    timer = setTimeout(fire, Math.ceil(slot - now)); // a timer takes whole milliseconds
  };
  globalThis.requestAnimationFrame = (callback) => {
    const handle = nextHandle++;
    callbacks.set(handle, callback);
    schedule();
    return handle;
  };
  globalThis.cancelAnimationFrame = (handle) => { callbacks.delete(handle); };
}

// ------------------------------------------------------------------ scene
const renderer = new THREE.WebGLRenderer({ antialias: false });
renderer.setPixelRatio(1);
renderer.setSize(window.innerWidth, window.innerHeight);
renderer.xr.enabled = true;
renderer.xr.setReferenceSpaceType('local-floor');
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x303640);
// a view with no pixels is not drawn: three.js draws every object once per XR view, and an
// emulated one-eye headset (IWER without stereo) has a second view 0 pixels wide, whose
// vertices would still be shaded.  Called after three.js set this frame's XR cameras (and
// their layers, which it sets again each frame); a headset's eyes all have pixels.
scene.onBeforeRender = (_renderer, _scene, viewer) => {
  if (!viewer.isArrayCamera) return;
  for (const view of viewer.cameras) {
    if (view.viewport.z <= 0 || view.viewport.w <= 0) view.layers.disableAll();
  }
};
const camera = new THREE.PerspectiveCamera(70, window.innerWidth / window.innerHeight, 0.02, 50);
camera.position.set(0, 1.6, 0.5);
scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(2, 4, 3);
scene.add(sun);

// the robot's world (its base frame, z up) placed in the headset's frame by the inverse map
const world = new THREE.Group();
world.matrixAutoUpdate = false;
scene.add(world);
const floorGrid = new THREE.GridHelper(8, 16, 0x888888, 0x555555);
floorGrid.rotation.x = Math.PI / 2; // the grid's plane is the robot's xy plane
world.add(floorGrid);
const ball = new THREE.Mesh(new THREE.SphereGeometry(0.035, 20, 12),
  new THREE.MeshStandardMaterial({ color: 0xd8f040 }));
ball.visible = false;
world.add(ball);
const launch = new THREE.Mesh(new THREE.SphereGeometry(0.05, 16, 10),
  new THREE.MeshStandardMaterial({ color: 0xe65028 }));
world.add(launch);
// the session's counters, as the panel shows them, on a board above the launch point facing
// the robot (where the operator stands), and the buttons that throw and place: an operator
// alone in the headset need not take it off to throw or to see how it went.  Redrawn only when
// the counters change.
// 1.2 m wide: from the operator, 3.5 m away, its 60-pixel font is 1.2 degrees high, about 29
// pixels in a Quest 3's eye (25 pixels per degree)
const BOARD_PIXELS = [1024, 256];
const BOARD_METRES = [1.2, 0.3];
const BOARD_ABOVE_LAUNCH = 0.6; // m: its lower edge 0.45 m above the ball's start
const boardCanvas = document.createElement('canvas');
[boardCanvas.width, boardCanvas.height] = BOARD_PIXELS;
const boardTexture = new THREE.CanvasTexture(boardCanvas);
boardTexture.colorSpace = THREE.SRGBColorSpace;
const board = new THREE.Mesh(new THREE.PlaneGeometry(...BOARD_METRES),
  new THREE.MeshBasicMaterial({ map: boardTexture }));
board.name = 'counters-board';
world.add(board);
let boardShown = null;

// the board's two lines for the frame's counters (the panel's: catch ratio = caught / the
// throws that enter the workspace, the unreachable left out)
function boardLines(counters) {
  const c = { caught: 0, missed: 0, unreachable: 0, throws: 0, ...counters };
  const reachable = c.throws - c.unreachable;
  const ratio = reachable > 0 ? `${Math.round((100 * c.caught) / reachable)} %` : '-';
  return [`caught ${c.caught} · missed ${c.missed} · unreachable ${c.unreachable}`,
    `catch ratio ${ratio} of ${reachable} · B/Y throw · A/X place`];
}

function drawBoard(counters) {
  const lines = boardLines(counters);
  const text = lines.join('\n');
  if (text === boardShown) return;
  const g = boardCanvas.getContext('2d');
  g.fillStyle = '#14181e';
  g.fillRect(0, 0, ...BOARD_PIXELS);
  g.fillStyle = '#f0f0f0';
  g.font = '60px system-ui, sans-serif';
  g.textAlign = 'center';
  g.textBaseline = 'middle';
  lines.forEach((line, i) => g.fillText(line, BOARD_PIXELS[0] / 2, (BOARD_PIXELS[1] * (i + 0.5)) / 2,
    BOARD_PIXELS[0] - 32));
  boardTexture.needsUpdate = true;
  boardShown = text;
  state.board = { lines, redrawn: (state.board ? state.board.redrawn : 0) + 1 };
}
drawBoard({});

// above the launch point, turned to face the robot's base at the board's height
function placeBoard(start) {
  board.position.set(start[0], start[1], start[2] + BOARD_ABOVE_LAUNCH);
  world.updateMatrixWorld(true);
  board.lookAt(world.localToWorld(new THREE.Vector3(0, 0, start[2] + BOARD_ABOVE_LAUNCH)));
}
// the operator's own controller or hand (headset frame), drawn where it is in this XR frame:
// three.js places these groups from the frame's poses before the frame callback runs, with no
// loop in between.  The models are the WebXR input profiles' (vendored: the Quests'
// controllers, the generic trigger-squeeze-thumbstick controller other makers' profiles fall
// back to, and the tracked hand's mesh), loaded by three.js's model factories; an input with
// no model (another controller, or its model still loading) gets a sphere at its tracked
// point instead, blue open and green closed.
const PROFILES = '/xr/vendor/input-profiles/profiles';
const controllerModels = new XRControllerModelFactory().setPath(PROFILES);
const handModels = new XRHandModelFactory().setPath(`${PROFILES}/generic-hand/`);
// per input index: its source while connected, and its controller and hand models
const inputModels = [0, 1].map((i) => {
  const grip = renderer.xr.getControllerGrip(i);
  const controller = controllerModels.createControllerModel(grip);
  grip.add(controller);
  scene.add(grip);
  const handSpace = renderer.xr.getHand(i);
  const hand = handModels.createHandModel(handSpace, 'mesh');
  handSpace.add(hand);
  scene.add(handSpace);
  const entry = { source: null, controller, hand };
  grip.addEventListener('connected', (event) => { entry.source = event.data; });
  grip.addEventListener('disconnected', () => { entry.source = null; });
  return entry;
});
state.inputModels = inputModels;
const OPEN_COLOR = 0x78b4ff;
const CLOSED_COLOR = 0x40d060;
const handMarker = new THREE.Mesh(new THREE.SphereGeometry(0.03, 16, 10),
  new THREE.MeshStandardMaterial({ color: OPEN_COLOR, transparent: true, opacity: 0.6 }));
handMarker.name = 'input-marker';
handMarker.visible = false;
scene.add(handMarker);
// the desktop view's hand (robot frame), drawn where the loop's frame says (app/scene.py
// hand_drawn_at): on the gripper, open or closed with the grip, and where the hand really
// is, tinted, outside the workspace
const handModel = new THREE.Group();
handModel.name = 'hand-model';
handModel.visible = false;
world.add(handModel);
const handMeshes = { open: null, closed: null };
let robot = null;
// the URDF and the hand meshes are asked for once: a config that arrives while they load (a
// new map: placement, calibration) must not load a second set
let modelsRequested = false;
// the three.js scene, for benchmarks/xr_draw_cost.py, whose pages change what is drawn in it
state.scene = scene;

function applyConfig(config) {
  state.config = config;
  const m = config.map; // p_robot = s R p_xr + t; the world group is its inverse
  const r = m.rotation;
  const forward = new THREE.Matrix4().set(
    m.scale * r[0][0], m.scale * r[0][1], m.scale * r[0][2], m.translation[0],
    m.scale * r[1][0], m.scale * r[1][1], m.scale * r[1][2], m.translation[1],
    m.scale * r[2][0], m.scale * r[2][1], m.scale * r[2][2], m.translation[2],
    0, 0, 0, 1);
  world.matrix.copy(forward.invert());
  world.matrixWorldNeedsUpdate = true;
  launch.position.fromArray(config.start);
  placeBoard(config.start);
  ball.scale.setScalar(config.ball_radius / 0.035);
  if (!modelsRequested) loadModels(config);
}

// the robot (urdf-loader) and the desktop view's hand meshes, loaded once
function loadModels(config) {
  modelsRequested = true;
  new URDFLoader().load(`/xr/${config.urdf}`, (loaded) => {
    robot = loaded;
    world.add(robot);
    state.robotLoaded = true;
  }, undefined, (error) => state.errors.push(`URDF: ${error}`));
  const hand = config.hand;
  const loader = new STLLoader();
  const names = ['open', 'closed'];
  Promise.all(names.map((name) => loader.loadAsync(`/xr/${hand[name]}`))).then((geometries) => {
    names.forEach((name, i) => {
      geometries[i].computeVertexNormals();
      const mesh = new THREE.Mesh(geometries[i], new THREE.MeshStandardMaterial({
        color: new THREE.Color().setRGB(...hand.color.map((c) => c / 255), THREE.SRGBColorSpace),
        transparent: true, opacity: hand.opacity, depthWrite: false }));
      mesh.name = `hand-${name}`;
      mesh.visible = name === 'open';
      handMeshes[name] = mesh;
      handModel.add(mesh);
    });
    state.handLoaded = true;
  }, (error) => state.errors.push(`hand meshes: ${error}`));
}

function applyFrame(frame) {
  if (robot !== null) {
    state.config.joints.forEach((name, i) => robot.setJointValue(name, frame.cfg[i]));
  }
  ball.visible = frame.ball !== null;
  if (frame.ball !== null) ball.position.fromArray(frame.ball);
  drawHandModel(frame);
  drawBoard(frame.counters);
  state.applied = frame;
  state.framesApplied += 1;
}

const handRotation = new THREE.Matrix4();
function drawHandModel(frame) {
  const drawn = frame.hand_model;
  handModel.visible = drawn !== null && state.handLoaded;
  if (!handModel.visible) return;
  const r = drawn.R;
  handRotation.set(r[0][0], r[0][1], r[0][2], 0, r[1][0], r[1][1], r[1][2], 0,
    r[2][0], r[2][1], r[2][2], 0, 0, 0, 0, 1);
  handModel.quaternion.setFromRotationMatrix(handRotation);
  handModel.position.fromArray(drawn.p);
  const hand = state.config.hand;
  const rgb = (drawn.merged ? hand.color : hand.far_color).map((c) => c / 255);
  for (const [name, mesh] of Object.entries(handMeshes)) {
    mesh.visible = (name === 'closed') === frame.grip;
    mesh.material.color.setRGB(...rgb, THREE.SRGBColorSpace);
  }
}

// ------------------------------------------------------------------ the socket (its worker)
// The WebSocket lives in a worker (xr-socket.js), which reads it while this thread draws and
// puts the newest frame in a shared buffer that the frame callback reads as it starts
// (takeSharedFrame); a page that is not cross-origin isolated, or opened with
// ?transport=message, gets the frames as messages from the worker instead.
const FRAME_BUFFER_BYTES = 64 * 1024;
const shared = self.crossOriginIsolated && params.get('transport') !== 'message';
state.transport = shared ? 'shared' : 'message';
const sharedBuffer = shared ? new SharedArrayBuffer(16 + FRAME_BUFFER_BYTES) : null;
const socket = new Worker('/xr/xr-socket.js');
let conn = 0; // the worker's connection this page's poses are numbered for
let seq = 0;

function send(message) {
  if (!state.connected) return false;
  socket.postMessage({ type: 'send', message, conn });
  return true;
}

function takeFrame(frame, receivedAt) {
  frame.receivedAt = receivedAt; // when the worker had it (ms since the epoch)
  state.frame = frame;
  state.framesReceived += 1;
}

socket.onmessage = (event) => {
  const message = event.data;
  if (message.type === 'status') {
    state.connected = message.connected;
    if (message.connected) { // a new connection: the server numbers the poses afresh
      conn = message.conn;
      seq = 0;
      if (state.session) send({ type: 'session', state: 'started', mode: state.session });
    }
    showStatus();
  } else if (message.type === 'frame') {
    takeFrame(message.frame, message.frame.receivedAt);
  } else if (message.type === 'config') {
    applyConfig(message);
  } else if (message.type === 'pong') {
    state.rtt.push(message.rtt);
  } else if (message.type === 'error') {
    state.errors.push(message.reason);
    if (state.errors.length > 50) state.errors.shift();
  }
};
{
  const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
  const token = params.get('token');
  const query = token === null ? '' : `?token=${encodeURIComponent(token)}`;
  socket.postMessage({ type: 'init', url: `${scheme}://${location.host}/xr/ws${query}`,
    shared: sharedBuffer });
}

// the newest frame in the shared buffer, if the page has not taken it yet (the worker's
// sequence lock: odd while it writes, and read again if it changed during the copy)
const sequence = shared ? new Int32Array(sharedBuffer, 0, 2) : null;
const receivedStamp = shared ? new Float64Array(sharedBuffer, 0, 2) : null;
const frameBytes = shared ? new Uint8Array(sharedBuffer, 16) : null;
const decoder = new TextDecoder();
let takenVersion = 0;
function takeSharedFrame() {
  if (sequence === null) return;
  for (let attempt = 0; attempt < 4; attempt += 1) {
    const version = Atomics.load(sequence, 0);
    if (version === takenVersion) return;
    if ((version & 1) === 1) continue;
    const bytes = frameBytes.slice(0, Atomics.load(sequence, 1)); // a copy, not shared
    const receivedAt = receivedStamp[1];
    if (Atomics.load(sequence, 0) !== version) continue;
    takenVersion = version;
    takeFrame(JSON.parse(decoder.decode(bytes)), receivedAt);
    return;
  }
}

// the page's socket round trip (the worker's: the path the frames take up to the shared
// buffer), the latency benchmark's baseline
state.ping = (id) => {
  if (!state.connected) return false;
  socket.postMessage({ type: 'ping', id });
  return true;
};

function showStatus() {
  const link = state.connected ? 'connected' : 'disconnected (retrying)';
  const rate = xrSession !== null && xrSession.frameRate ? ` · ${xrSession.frameRate} Hz` : '';
  const notice = state.notice ? ` · ${state.notice}` : '';
  statusEl.textContent = `${link}${state.session ? ` · ${state.session}${rate}` : ''}${notice}`;
}

// ------------------------------------------------------------------ the operator's hand
const PINCH_CLOSE = 0.02; // thumb tip to index tip, metres
const PINCH_OPEN = 0.035;
let pinched = false;

// the input that moves the gripper: a tracked controller or hand, the one of the hand the
// app's input follows (config.follow, from webxr:hand=left|right), else the right one when
// both are tracked.  Only 'tracked-pointer' inputs are tracked all the time: a
// 'transient-pointer' (the Vision Pro's look and pinch, present only while a pinch lasts, its
// grip at the pinch and with no trigger) is left out, so that a pinch does not take the
// gripper from the wrist
function chooseSource(session) {
  const follow = state.config ? state.config.follow : null;
  let chosen = null;
  for (const source of session.inputSources) {
    if (source.targetRayMode !== 'tracked-pointer') continue;
    if (!source.gripSpace && !source.hand) continue;
    if (follow && source.handedness !== follow) continue;
    if (chosen === null || source.handedness === 'right') chosen = source;
  }
  return chosen;
}

function readHand(frame, space, source) {
  if (source.hand) {
    const wrist = frame.getJointPose(source.hand.get('wrist'), space);
    const thumb = frame.getJointPose(source.hand.get('thumb-tip'), space);
    const index = frame.getJointPose(source.hand.get('index-finger-tip'), space);
    if (!wrist) return null;
    if (thumb && index) {
      const a = thumb.transform.position;
      const b = index.transform.position;
      const d = Math.hypot(a.x - b.x, a.y - b.y, a.z - b.z);
      pinched = pinched ? d < PINCH_OPEN : d < PINCH_CLOSE;
    }
    return { source: 'hand', transform: wrist.transform, grip: pinched };
  }
  const grip = frame.getPose(source.gripSpace, space);
  if (!grip) return null;
  const trigger = source.gamepad && source.gamepad.buttons.length > 0
    ? source.gamepad.buttons[0].pressed : false;
  return { source: 'controller', transform: grip.transform, grip: trigger };
}

// whether the input `source` is drawn by its model (loaded, and its source still connected)
function hasModel(source) {
  const entry = inputModels.find((e) => e.source === source);
  if (entry === undefined) return false;
  return (source.hand ? entry.hand : entry.controller).children.length > 0;
}

// the sphere at the tracked point (grip or wrist) of an input drawn by no model of its own
function drawMarker(source, hand) {
  handMarker.visible = hand !== null && !hasModel(source);
  if (!handMarker.visible) return;
  const t = hand.transform.position;
  handMarker.position.set(t.x, t.y, t.z);
  handMarker.material.color.set(hand.grip ? CLOSED_COLOR : OPEN_COLOR);
}

// the driving input's buttons (xr-standard mapping) last frame: A/X (4) places the robot in
// front of the operator, B/Y (5) throws a ball; each acts once per press
const BUTTONS = { place: 4, throw: 5 };
const wasPressed = { place: false, throw: false };
state.asked = { place: 0, throw: 0 };

function sendPose(time, frame) {
  const space = renderer.xr.getReferenceSpace();
  const session = renderer.xr.getSession();
  if (!space || !session) return;
  const source = chooseSource(session);
  const hand = source === null ? null : readHand(frame, space, source);
  drawMarker(source, hand);
  if (hand === null) return;
  const t = hand.transform;
  const p = [t.position.x, t.position.y, t.position.z];
  const q = [t.orientation.x, t.orientation.y, t.orientation.z, t.orientation.w];
  const message = { type: 'pose', seq: seq++, t: performance.now(), source: hand.source, p, q,
    grip: hand.grip, handedness: source.handedness };
  const viewer = frame.getViewerPose(space);
  if (viewer) {
    const v = viewer.transform;
    message.head = { p: [v.position.x, v.position.y, v.position.z],
      q: [v.orientation.x, v.orientation.y, v.orientation.z, v.orientation.w] };
  }
  if (send(message)) {
    state.posesSent += 1;
    const probe = state.probe;
    if (probe !== null && probe.sentAt === null && state.lastSent !== null
        && Math.hypot(p[0] - state.lastSent[0], p[1] - state.lastSent[1],
          p[2] - state.lastSent[2]) > probe.threshold) {
      probe.sentAt = message.t; // the pose event: the first message carrying the new pose
      probe.seq = message.seq;
    }
    state.lastSent = p;
  }
  for (const [type, index] of Object.entries(BUTTONS)) {
    const pressed = Boolean(source.gamepad && source.gamepad.buttons.length > index
      && source.gamepad.buttons[index].pressed);
    if (pressed && !wasPressed[type] && send({ type })) state.asked[type] += 1;
    wasPressed[type] = pressed;
  }
}

// the latency probe (benchmarks/teleop_latency.py): after the pose moves by more than
// `threshold` metres, the first rendered frame whose tcp moved by more than `tcpThreshold`
state.startProbe = (threshold, tcpThreshold) => {
  state.probe = { threshold, tcpThreshold, sentAt: null,
    tcp0: state.frame ? state.frame.tcp.slice() : null };
};

// an input other than this page (the mouse, the PATRIOT): the benchmark arms the probe, makes
// the move and then says when (`sentAtEpoch`, ms since the epoch: its clock and this page's
// `performance.timeOrigin + performance.now()` are the same machine's)
state.startExternalProbe = (tcpThreshold) => {
  state.probe = { external: true, tcpThreshold, sentAtEpoch: null, seenAtEpoch: null,
    tcp0: state.frame ? state.frame.tcp.slice() : null };
};

// the hops of the frame that ended a probe (ms since the epoch): the event, the app's stamps
// (app/xr_server.py frame_message), this page's receipt and the frame callback that drew it
function frameHops() {
  const f = state.frame;
  return { ...f.trace, received: f.receivedAt, applied: f.appliedAt };
}

function noteHops(probe, eventAt, hops, drawnAt) {
  state.hops.push({ event: eventAt, seq: probe.seq === undefined ? null : probe.seq, ...hops,
    drawn: drawnAt });
}

function checkProbe(time) {
  const probe = state.probe;
  if (probe === null || state.frame === null || probe.tcp0 === null) return;
  if (!probe.external && probe.sentAt === null) return;
  const tcp = state.frame.tcp;
  const moved = Math.hypot(tcp[0] - probe.tcp0[0], tcp[1] - probe.tcp0[1], tcp[2] - probe.tcp0[2]);
  if (probe.external) {
    if (probe.seenAtEpoch === null && moved > probe.tcpThreshold) {
      probe.seenAtEpoch = epochNow();
      probe.hops = frameHops();
    }
    if (probe.seenAtEpoch !== null && probe.sentAtEpoch !== null) {
      state.latency.push(probe.seenAtEpoch - probe.sentAtEpoch);
      noteHops(probe, probe.sentAtEpoch, probe.hops, probe.seenAtEpoch);
      state.probe = null;
    }
    return;
  }
  if (moved > probe.tcpThreshold) {
    const now = performance.now();
    state.latency.push(now - probe.sentAt);
    noteHops(probe, performance.timeOrigin + probe.sentAt, frameHops(),
      performance.timeOrigin + now);
    state.probe = null;
  }
}

// ------------------------------------------------------------------ the frame loop
let appliedFrame = null;
renderer.setAnimationLoop((time, frame) => {
  if (frame) sendPose(time, frame);
  takeSharedFrame();
  if (state.frame !== null && state.frame !== appliedFrame && state.config !== null) {
    state.frame.appliedAt = epochNow(); // the frame callback that draws it
    applyFrame(state.frame);
    appliedFrame = state.frame;
  }
  if (state.render) renderer.render(scene, camera);
  checkProbe(time);
});

// the display rates (Hz) the headset's session offers, and one of them asked for (?rate=)
state.frameRates = () => (xrSession !== null && xrSession.supportedFrameRates
  ? Array.from(xrSession.supportedFrameRates) : []);
state.setFrameRate = async (rate) => {
  if (xrSession === null) throw new Error('no immersive session: enter VR first');
  const offered = state.frameRates();
  if (!offered.includes(Number(rate)) || typeof xrSession.updateTargetFrameRate !== 'function') {
    throw new Error(`rate=${rate} is not a display rate this headset offers `
      + `(${offered.length > 0 ? offered.join(', ') : 'none'})`);
  }
  await xrSession.updateTargetFrameRate(Number(rate));
  state.notice = '';
  showStatus();
  return xrSession.frameRate;
};

// ------------------------------------------------------------------ entering a session
async function enter(mode) {
  const session = await navigator.xr.requestSession(mode, {
    requiredFeatures: ['local-floor'],
    optionalFeatures: ['hand-tracking'],
  });
  await renderer.xr.setSession(session);
  xrSession = session;
  if (mode === 'immersive-ar') scene.background = null; // passthrough
  state.session = mode;
  if (params.get('rate') !== null) { // refused: said in the status line, and the rate stays
    await state.setFrameRate(params.get('rate')).catch((e) => {
      state.errors.push(`${e}`);
      state.notice = e.message;
    });
  }
  send({ type: 'session', state: 'started', mode });
  showStatus();
  session.addEventListener('end', () => {
    xrSession = null;
    state.session = '';
    send({ type: 'session', state: 'ended', mode });
    showStatus();
  });
}

vrButton.onclick = () => enter('immersive-vr').catch((e) => state.errors.push(`${e}`));
arButton.onclick = () => enter('immersive-ar').catch((e) => state.errors.push(`${e}`));
placeButton.onclick = () => send({ type: 'place' });
if (navigator.xr) {
  navigator.xr.isSessionSupported('immersive-vr').then((ok) => { vrButton.disabled = !ok; });
  navigator.xr.isSessionSupported('immersive-ar').then((ok) => {
    arButton.hidden = !ok;
    arButton.disabled = !ok;
  });
  placeButton.disabled = false;
} else {
  statusEl.textContent = 'this browser has no WebXR (a secure context is needed: serve --tls)';
}
window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});
