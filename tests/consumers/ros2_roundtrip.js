// Consumer of `symdock export --format ros2`: parses the YAML (js-yaml), encodes it as a ROS 2
// trajectory_msgs/msg/JointTrajectory with the real ROS 2 Humble message definitions
// (@foxglove/rosmsg-msgs-common) into CDR (@foxglove/rosmsg2-serialization MessageWriter), decodes
// the CDR (MessageReader), checks that the decoded message equals the YAML's field by field, and
// recomputes the file's content_crc32 (zlib.crc32, CRC-32/ISO-HDLC) from the DECODED message.
// Usage: node ros2_roundtrip.js FILE  -> prints one JSON object; exit 1 on any difference.
"use strict";
const fs = require("fs");
const zlib = require("zlib");
const yaml = require("js-yaml");
const { ros2humble } = require("@foxglove/rosmsg-msgs-common");
const { MessageWriter, MessageReader } = require("@foxglove/rosmsg2-serialization");

const text = fs.readFileSync(process.argv[2], "utf8");
const doc = yaml.load(text);
const meta = JSON.parse(text.split("\n")[0].replace(/^# symdock-metadata: /, ""));

const root = ros2humble["trajectory_msgs/JointTrajectory"];
const defs = [root, ...Object.values(ros2humble).filter((d) => d !== root)];
const f64 = (a) => Float64Array.from(a);
const msg = {
  header: { stamp: { sec: doc.header.stamp.sec, nanosec: doc.header.stamp.nanosec }, frame_id: doc.header.frame_id },
  joint_names: doc.joint_names,
  points: doc.points.map((p) => ({
    positions: f64(p.positions),
    velocities: f64(p.velocities),
    accelerations: f64(p.accelerations),
    effort: f64(p.effort),
    time_from_start: { sec: p.time_from_start.sec, nanosec: p.time_from_start.nanosec },
  })),
};
const writer = new MessageWriter(defs);
const cdr = writer.writeMessage(msg);
const back = new MessageReader(defs).readMessage(cdr);

const diffs = [];
const same = (a, b, where) => {
  if (a.length !== b.length) diffs.push(`${where}: length ${a.length} != ${b.length}`);
  for (let i = 0; i < Math.min(a.length, b.length); ++i) {
    if (!Object.is(a[i], b[i])) diffs.push(`${where}[${i}]: ${a[i]} != ${b[i]}`);
  }
};
if (back.header.frame_id !== msg.header.frame_id) diffs.push("header.frame_id");
same(back.joint_names, msg.joint_names, "joint_names");
if (back.points.length !== msg.points.length) diffs.push("points length");
const crcInput = [];
back.points.forEach((p, i) => {
  const q = msg.points[i];
  for (const k of ["positions", "velocities", "accelerations", "effort"]) same(Array.from(p[k]), Array.from(q[k]), `points[${i}].${k}`);
  if (p.time_from_start.sec !== q.time_from_start.sec || p.time_from_start.nanosec !== q.time_from_start.nanosec) {
    diffs.push(`points[${i}].time_from_start`);
  }
  crcInput.push(p.time_from_start.sec, p.time_from_start.nanosec, ...p.positions, ...p.velocities, ...p.accelerations, ...p.effort);
});
const buf = Buffer.alloc(8 * crcInput.length);
crcInput.forEach((v, i) => buf.writeDoubleLE(v, 8 * i));
const crc = "0x" + (zlib.crc32(buf) >>> 0).toString(16).padStart(8, "0");
if (crc !== meta.content_crc32) diffs.push(`content_crc32 ${crc} != ${meta.content_crc32}`);
const last = back.points[back.points.length - 1];
console.log(JSON.stringify({
  equal: diffs.length === 0, diffs: diffs.slice(0, 5), cdr_bytes: cdr.byteLength, points: back.points.length,
  joints: back.joint_names.length, content_crc32: crc, last_time: [last.time_from_start.sec, last.time_from_start.nanosec],
  last_positions: Array.from(last.positions),
}));
process.exit(diffs.length === 0 ? 0 : 1);
