// Message decoders for the channels the bridge advertises (and a recording's channels): omgidl
// schemas (the Singularis topics) with @foxglove/omgidl-serialization, ros2msg schemas (the
// robot's /robot_description, /joint_states, /tf) with @foxglove/rosmsg2-serialization: the
// readers Foxglove itself uses.
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader as IdlReader } from "@foxglove/omgidl-serialization";
import { parse as parseRosMsg } from "@foxglove/rosmsg";
import { MessageReader as Ros2Reader } from "@foxglove/rosmsg2-serialization";

// {schemaName, schema (text), schemaEncoding, encoding} -> (bytes) => message; throws if unsupported.
export function makeDecoder(channel) {
  if (channel.encoding !== "cdr") throw new Error(`${channel.topic}: encoding ${channel.encoding} is not cdr`);
  if (channel.schemaEncoding === "omgidl") {
    const reader = new IdlReader(channel.schemaName, parseIDL(channel.schema));
    return (bytes) => reader.readMessage(bytes);
  }
  if (channel.schemaEncoding === "ros2msg") {
    const reader = new Ros2Reader(parseRosMsg(channel.schema, { ros2: true }));
    return (bytes) => reader.readMessage(bytes);
  }
  throw new Error(`${channel.topic}: schema encoding ${channel.schemaEncoding} is not supported`);
}

export function stampNs(time) {
  // builtin_interfaces/Time {sec, nanosec}
  return BigInt(time.sec) * 1000000000n + BigInt(time.nanosec);
}
