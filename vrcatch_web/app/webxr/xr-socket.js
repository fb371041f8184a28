// The WebXR page's WebSocket, in a worker of its own (a classic dedicated worker).
//
// The page's main thread is busy drawing, and while it draws it reads no message: a frame
// that arrived would wait for the end of that drawing, and then for the next frame callback,
// before it could be shown (docs/webxr.md measured the page's own ping at 80-110 ms on the
// main thread against 5 ms here).  So this worker owns the socket.  It sends what the page
// posts to it (poses, pings, the session, "place"), acknowledges each loop frame as it arrives
// (the server's flow control: app/xr_server.py) and puts the newest frame where the page's next
// frame callback takes it:
//
// - in a SharedArrayBuffer when the page is cross-origin isolated (the server sends the
//   headers for it), behind a sequence lock: nothing for the main thread to receive, the
//   frame callback reads the newest frame when it starts;
// - else (or with ?transport=message) in a message to the page, as a page without a worker
//   would get it.
//
// Messages from the page: {type: 'init', url, shared}, {type: 'send', message, conn} (a
// message numbered for connection `conn`: dropped if the socket reconnected since),
// {type: 'ping', id}.  To the page: {type: 'status', connected, conn}, {type: 'config'|'error'
// ...} as the server sent them, {type: 'pong', id, rtt}, {type: 'frame', frame} (no shared
// buffer).

// the shared buffer's layout: int32 [0] the sequence (odd while a frame is written), [1] the
// frame's length in bytes; float64 [1] when this worker received it (ms since the epoch);
// bytes from 16 the frame's JSON text
const HEADER_BYTES = 16;
const encoder = new TextEncoder();
let url = null;
let ws = null;
let conn = 0;
let retry = 250;
let shared = null; // {sequence: Int32Array, received: Float64Array, bytes: Uint8Array}
const pings = new Map();
const epochNow = () => performance.timeOrigin + performance.now();

function publish(text, receivedAt) {
  if (shared === null) return false;
  const { sequence, received, bytes } = shared;
  const encoded = encoder.encode(text);
  if (encoded.length > bytes.length) return false; // too big for the buffer: as a message
  const version = Atomics.load(sequence, 0);
  Atomics.store(sequence, 0, version + 1); // odd: being written
  bytes.set(encoded);
  received[1] = receivedAt;
  Atomics.store(sequence, 1, encoded.length);
  Atomics.store(sequence, 0, version + 2);
  return true;
}

function connect() {
  ws = new WebSocket(url);
  ws.onopen = () => {
    conn += 1;
    retry = 250;
    postMessage({ type: 'status', connected: true, conn });
  };
  ws.onmessage = (event) => {
    const receivedAt = epochNow();
    const message = JSON.parse(event.data);
    if (message.type === 'frame') {
      // flow control: the server sends the next frame once this one is acknowledged
      ws.send(JSON.stringify({ type: 'ack', id: message.n }));
      if (!publish(event.data, receivedAt)) {
        message.receivedAt = receivedAt;
        postMessage({ type: 'frame', frame: message });
      }
    } else if (message.type === 'pong') {
      const sent = pings.get(message.id);
      if (sent !== undefined) {
        pings.delete(message.id);
        postMessage({ type: 'pong', id: message.id, rtt: performance.now() - sent });
      }
    } else {
      postMessage(message);
    }
  };
  ws.onclose = () => {
    postMessage({ type: 'status', connected: false, conn });
    setTimeout(connect, retry); // resume: the server numbers the page's poses afresh
    retry = Math.min(retry * 2, 4000);
  };
}

onmessage = (event) => {
  const request = event.data;
  if (request.type === 'init') {
    url = request.url;
    if (request.shared) {
      shared = {
        sequence: new Int32Array(request.shared, 0, 2),
        received: new Float64Array(request.shared, 0, 2),
        bytes: new Uint8Array(request.shared, HEADER_BYTES),
      };
    }
    connect();
  } else if (ws !== null && ws.readyState === WebSocket.OPEN) {
    if (request.type === 'send' && request.conn === conn) {
      ws.send(JSON.stringify(request.message));
    } else if (request.type === 'ping') {
      pings.set(request.id, performance.now());
      ws.send(JSON.stringify({ type: 'ping', id: request.id }));
    }
  }
};
