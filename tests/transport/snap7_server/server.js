'use strict';
// Snap7 S7 server on loopback for the rlc transport tests.
//
//   node server.js PORT DB:SIZE [DB:SIZE ...]
//
// Registers each DB (zero-filled, SIZE bytes, at most 65535) with RegisterArea,
// serves it on 127.0.0.1:PORT and prints "ready" on stdout once listening.
// Stops cleanly on SIGTERM/SIGINT; the tests also SIGKILL / SIGSTOP it on purpose.
const snap7 = require('node-snap7');

function fail(msg) {
  process.stderr.write('server.js: ' + msg + '\n');
  process.exit(2);
}

const args = process.argv.slice(2);
if (args.length < 1) fail('usage: node server.js PORT DB:SIZE [DB:SIZE ...]');
const port = Number(args[0]);
if (!Number.isInteger(port) || port <= 0 || port > 65535) fail('bad port ' + args[0]);

const server = new snap7.S7Server();
const buffers = [];  // keep references (Snap7 copies them anyway)
for (const spec of args.slice(1)) {
  const m = /^(\d+):(\d+)$/.exec(spec);
  if (!m) fail('bad DB spec ' + spec + ' (want DB:SIZE)');
  const db = Number(m[1]);
  const size = Number(m[2]);
  if (size < 1 || size > 65535) fail('bad DB size ' + spec);
  const buf = Buffer.alloc(size);
  buffers.push(buf);
  if (!server.RegisterArea(server.srvAreaDB, db, buf)) fail('RegisterArea failed for DB' + db);
}

if (!server.SetParam(server.LocalPort, port)) fail('SetParam(LocalPort) failed');
if (server.StartTo('127.0.0.1') === false) {
  fail('StartTo failed: ' + server.ErrorText(server.LastError()));
}
process.stdout.write('ready\n');

function stop() {
  server.Stop();
  process.exit(0);
}
process.on('SIGTERM', stop);
process.on('SIGINT', stop);
// Snap7 serves from its own threads; keep the event loop alive.
setInterval(() => {}, 1 << 30);
