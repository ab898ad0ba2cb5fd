#!/usr/bin/env python3
"""Bad plugin manifests, each refused by `singularis describe --plugin LIB` with exit 2 and one line
naming the manifest file and the line (and the field, when the JSON is well-formed):

  test_manifest_fuzz.py EXE PLUGIN_SO SEED

Each case copies PLUGIN_SO (a genuine plugin, whose manifest the build wrote beside it) into a
directory of its own, beside a broken copy of its manifest:

  * malformed JSON: the text cut at a random point, a byte replaced by one that JSON does not
    allow there, a closing bracket removed, a key given twice, nesting 10000 deep;
  * a field removed from a random object, a value replaced by one of another JSON type, an
    unknown field added, a value out of its range or not one of its choices;
  * a manifest of 4 MiB + 1 byte, one that is a directory, one that is a FIFO nobody writes.

No case may crash, hang, be accepted, or leave a file behind; nothing of the library runs (the
manifest is read first, and describe never loads a library).
"""
import json
import os
import random
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fuzz_support import Surface, refused_naming  # noqa: E402

exe, plugin, seed = sys.argv[1], sys.argv[2], int(sys.argv[3])
rng = random.Random(seed)
good = open(plugin + ".manifest.json").read()
doc = json.loads(good)
LIB = "libfuzzed.so"


def objects(v, path=""):
    """(path, object) of every JSON object in v, the document first."""
    if isinstance(v, dict):
        yield path, v
        for k, x in v.items():
            yield from objects(x, (path + "." if path else "") + k)
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from objects(x, "%s[%d]" % (path, i))


def with_doc(change):
    d = json.loads(good)
    where = change(d)
    return json.dumps(d, indent=2), where


def other_type(v):
    if isinstance(v, bool):
        return "true"
    if isinstance(v, (int, float)):
        return "twelve"
    if isinstance(v, str):
        return 12
    if isinstance(v, list):
        return {"not": "a list"}
    if isinstance(v, dict):
        return [1, 2]
    return False


surface = Surface("manifest")


def add(name, text, *needles, kind="file"):
    def prepare(scratch, text=text, kind=kind):
        lib = shutil.copy(plugin, os.path.join(scratch, LIB))
        manifest = lib + ".manifest.json"
        if kind == "dir":
            os.mkdir(manifest)
        elif kind == "fifo":
            os.mkfifo(manifest)
        else:
            with open(manifest, "w") as f:
                f.write(text)
        return {"lib": lib, "manifest": manifest}
    surface.add(name, [exe, "describe", "--plugin", "{lib}"], refused_naming("{manifest}", *needles), prepare=prepare)


# Malformed JSON.
for i in range(25):
    cut = rng.randrange(1, len(good) - 3)
    add("cut-%d" % cut, good[:cut], "malformed JSON")
for i in range(25):
    at = rng.randrange(1, len(good) - 3)
    while good[at] in ' \n"' or good[at - 1] == "\\":
        at = rng.randrange(1, len(good) - 3)
    bad = rng.choice(["\x01", "}", "]", ",", ":", "#", "'"])
    if good[at].isalnum() and bad in ",:}]":  # inside a string those are just text: keep it outside
        bad = "\x01"
    text = good[:at] + bad + good[at + 1:]
    try:
        json.loads(text)
        continue  # still well-formed (a byte inside a string): not a malformed case
    except ValueError:
        pass
    add("byte-%d" % at, text, "malformed JSON")
add("no-last-brace", good.rstrip()[:-1], "malformed JSON")
add("key-twice", good.replace('"library":', '"library": "x", "library":', 1), "malformed JSON", "a key appears twice")
add("deep", good.replace('"ports": [', '"ports": ' + "[" * 10000, 1), "malformed JSON", "nested deeper than 32")

# Well-formed, wrong: every message names the field.
paths = list(objects(doc))
for i in range(30):
    path, obj = paths[rng.randrange(len(paths))]
    if not obj:
        continue
    key = rng.choice(sorted(obj))
    field = (path + "." if path else "") + key

    def drop(d, path=path, key=key):
        dict(objects(d))[path].pop(key)
    text, _ = with_doc(drop)
    add("drop-%s" % field, text, "field '%s': missing" % field)

    def retype(d, path=path, key=key):
        o = dict(objects(d))[path]
        o[key] = other_type(o[key])
    text, _ = with_doc(retype)
    add("retype-%s" % field, text, "field '%s" % field)

    def extra(d, path=path):
        dict(objects(d))[path]["bogus_field"] = 1
    text, _ = with_doc(extra)
    add("extra-%s" % path, text, "field '%s': unknown field" % ((path + "." if path else "") + "bogus_field"))

for name, change, field in [
    ("format", lambda d: d.update(singularis_plugin_manifest=2), "singularis_plugin_manifest"),
    ("digest", lambda d: d.update(sha256="0" * 63), "sha256"),
    ("direction", lambda d: d["component_types"][0]["ports"][0].update(direction="sideways"),
     "component_types[0].ports[0].direction"),
    ("depth", lambda d: d["component_types"][0]["ports"][0].update(depth=-1), "component_types[0].ports[0].depth"),
    ("port-type", lambda d: d["component_types"][0]["ports"][0].update(type="no::Such"), "component_types[0].ports[0].type"),
    ("kind", lambda d: d["component_types"][0]["parameters"][0].update(kind="float"),
     "component_types[0].parameters[0].kind"),
    ("type-name", lambda d: d["component_types"][0].update(type="has space"), "component_types[0].type"),
    ("max-size", lambda d: d["topic_types"][0].update(max_serialized_size=0), "topic_types[0].max_serialized_size"),
    ("twice", lambda d: d["component_types"].append(dict(d["component_types"][0])), "component_types[%d].type"
     % len(doc["component_types"])),
]:
    text, _ = with_doc(change)
    add("value-" + name, text, "field '%s'" % field)

add("huge", good + " " * (4 << 20), "a manifest may have")
add("directory", "", "not a regular file", kind="dir")
add("fifo", "", "not a regular file", kind="fifo")

surface.run()
sys.exit(surface.report())
