// Prints what a .vsix (a zip) holds, for the packaging checks of editors/test.sh:
//   node scripts/vsix-members.mjs FILE.vsix            the member names, one a line
//   node scripts/vsix-members.mjs FILE.vsix MEMBER     that member's text
// Reads the zip's central directory; members are stored or deflated (what vsce writes).
import { readFileSync } from "node:fs";
import { inflateRawSync } from "node:zlib";

const [file, wanted] = process.argv.slice(2);
const zip = readFileSync(file);
const end = zip.lastIndexOf(Buffer.from([0x50, 0x4b, 0x05, 0x06]));
if (end < 0) throw new Error(`${file}: not a zip file`);
let at = zip.readUInt32LE(end + 16);
let found = false;
const count = zip.readUInt16LE(end + 10);
for (let i = 0; i < count; i++) {
  if (zip.readUInt32LE(at) !== 0x02014b50) throw new Error(`${file}: bad central directory`);
  const method = zip.readUInt16LE(at + 10);
  const size = zip.readUInt32LE(at + 20);
  const nameLength = zip.readUInt16LE(at + 28);
  const skip = nameLength + zip.readUInt16LE(at + 30) + zip.readUInt16LE(at + 32);
  const local = zip.readUInt32LE(at + 42);
  const name = zip.toString("utf8", at + 46, at + 46 + nameLength);
  at += 46 + skip;
  if (wanted === undefined) {
    console.log(name);
  } else if (name === wanted) {
    const start = local + 30 + zip.readUInt16LE(local + 26) + zip.readUInt16LE(local + 28);
    const data = zip.subarray(start, start + size);
    // No process.exit here: it would cut off what a pipe has not taken yet.
    process.stdout.write(method === 8 ? inflateRawSync(data) : data);
    found = true;
    break;
  }
}
if (wanted !== undefined && !found) {
  console.error(`${file}: no member ${wanted}`);
  process.exit(1);
}
