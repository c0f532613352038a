// The node-mavlink peer of osprey's MAVLink codec test (README.md here; tests/peers/mavlink/
// node_peer_test.cpp). node-mavlink is an independent implementation of MAVLink: it only serves
// as the other end in tests, no code of it is in osprey.
//
//   node peer.js OSPREY_PORT KEY_HEX
//
// Binds 127.0.0.1 (an ephemeral port) and prints {"ready": PORT}. Every frame osprey sends is
// decoded by node-mavlink and printed as one JSON line (header, signature check, fields by their
// MAVLink names), then re-encoded by node-mavlink from the decoded values and sent back to
// 127.0.0.1:OSPREY_PORT as a MAVLink 2 frame, a signed MAVLink 2 frame and, for ids below 256, a
// MAVLink 1 frame. The signed echo of a signed frame keeps its link id and timestamp; the signed
// echo of an unsigned frame uses link id 9 and timestamps from 200000000 up (10 us units).
'use strict';
const dgram = require('dgram');
const { PassThrough } = require('stream');
const mavlink = require('node-mavlink');

const ospreyPort = Number(process.argv[2]);
const key = Buffer.from(process.argv[3], 'hex');
const registry = { ...mavlink.minimal.REGISTRY, ...mavlink.common.REGISTRY };
const START = mavlink.MavLinkProtocolV2.SIGNATURE_START_TIME;  // 2015-01-01 in ms
let ownTimestamp = 200000000;

const socket = dgram.createSocket('udp4');
const input = new PassThrough();
const packets = input.pipe(new mavlink.MavLinkPacketSplitter()).pipe(new mavlink.MavLinkPacketParser());

function send(buffer) {
  return new Promise((resolve) => socket.send(buffer, ospreyPort, '127.0.0.1', resolve));
}

function fieldsOf(clazz, data) {
  const out = {};
  for (const f of clazz.FIELDS) {
    const v = data[f.name];
    out[f.source] = typeof v === 'bigint' ? v.toString() : Array.isArray(v) ? v.map((e) => (typeof e === 'bigint' ? e.toString() : e)) : v;
  }
  return out;
}

// One packet at a time, so that the echoes leave in order.
let queue = Promise.resolve();
packets.on('data', (packet) => {
  queue = queue.then(async () => {
    const h = packet.header;
    const clazz = registry[h.msgid];
    const line = { msgid: h.msgid, seq: h.seq, sysid: h.sysid, compid: h.compid, protocol: packet.protocol.name };
    line.signed = packet.signature !== null;
    if (line.signed) {
      line.signature_ok = packet.signature.matches(key);
      line.link_id = packet.signature.linkId;
      line.timestamp = packet.signature.timestamp;
    }
    if (!clazz) {
      line.error = 'unknown message';
      console.log(JSON.stringify(line));
      return;
    }
    const data = packet.protocol.data(packet.payload, clazz);
    line.name = clazz.MSG_NAME;
    line.fields = fieldsOf(clazz, data);
    console.log(JSON.stringify(line));

    await send(new mavlink.MavLinkProtocolV2(h.sysid, h.compid).serialize(data, h.seq));
    const signer = new mavlink.MavLinkProtocolV2(h.sysid, h.compid, mavlink.MavLinkProtocolV2.IFLAG_SIGNED);
    const unsigned = signer.serialize(data, h.seq);
    const linkId = line.signed ? line.link_id : 9;
    const timestamp = line.signed ? line.timestamp : (ownTimestamp += 100);
    // sign() takes milliseconds since the Unix epoch and stores (ms - START) * 100.
    await send(signer.sign(unsigned, linkId, key, START + timestamp / 100));
    if (h.msgid < 256) await send(new mavlink.MavLinkProtocolV1(h.sysid, h.compid).serialize(data, h.seq));
  }).catch((e) => console.log(JSON.stringify({ error: String(e && e.stack ? e.stack : e) })));
});

socket.on('message', (buffer) => input.write(buffer));
socket.bind(0, '127.0.0.1', () => console.log(JSON.stringify({ ready: socket.address().port })));
// The test ends the peer with SIGTERM; a peer left alone ends after a minute.
setTimeout(() => process.exit(0), 60000).unref();
process.on('SIGTERM', () => process.exit(0));
