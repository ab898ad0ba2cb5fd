// A recording in the page: the MCAP file's bytes read with @mcap/core (through its index, else
// record by record when the file has no summary), chunks decompressed with fzstd / lz4js; the
// messages of the wanted schemas kept in log-time order with a decoder each.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { decompress as zstd } from "fzstd";

const decompressHandlers = {
  zstd: (buffer, size) => zstd(buffer, new Uint8Array(Number(size))),
};

export async function openRecording(bytes, wantedSchemas, makeDecoder) {
  const channels = new Map(); // id -> {topic, schemaName, decode}
  const messages = [];
  const description = [];
  const addChannel = (id, channel, schema) => {
    if (!schema) return;
    const c = { topic: channel.topic, schemaName: schema.name, decode: null };
    if (channel.topic === "/robot_description" || wantedSchemas.has(schema.name)) {
      c.decode = makeDecoder({
        topic: channel.topic,
        encoding: channel.messageEncoding,
        schemaName: schema.name,
        schemaEncoding: schema.encoding,
        schema: new TextDecoder().decode(schema.data),
      });
    }
    channels.set(id, c);
  };
  const take = (m) => {
    const c = channels.get(m.channelId);
    if (!c || !c.decode) return;
    if (c.topic === "/robot_description") {
      description.push(c.decode(m.data));
      return;
    }
    const data = m.data;
    messages.push({ topic: c.topic, schemaName: c.schemaName, logTime: m.logTime, decode: () => c.decode(data) });
  };
  let indexed = null;
  try {
    indexed = await McapIndexedReader.Initialize({
      readable: {
        size: async () => BigInt(bytes.byteLength),
        read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
      },
      decompressHandlers,
    });
  } catch {
    indexed = null; // no summary (a recording cut short): read it record by record
  }
  if (indexed) {
    for (const [id, channel] of indexed.channelsById) addChannel(id, channel, indexed.schemasById.get(channel.schemaId));
    for await (const m of indexed.readMessages()) take(m);
  } else {
    const reader = new McapStreamReader({ decompressHandlers });
    reader.append(bytes);
    const schemas = new Map();
    for (let r; (r = reader.nextRecord()); ) {
      if (r.type === "Schema") schemas.set(r.id, r);
      else if (r.type === "Channel") addChannel(r.id, r, schemas.get(r.schemaId));
      else if (r.type === "Message") take(r);
    }
  }
  messages.sort((a, b) => (a.logTime < b.logTime ? -1 : a.logTime > b.logTime ? 1 : 0));
  if (messages.length === 0) throw new Error("no message of the robot, the torques or the regions in the file");
  return { messages, description, start: messages[0].logTime, end: messages[messages.length - 1].logTime };
}
