"""Reads an MCAP file with the `mcap` package (an implementation independent of the C++ writer)
and prints one JSON summary on stdout: header, schemas, metadata and per channel its schema,
message count, log times, and how many messages fail their channel's JSON Schema (jsonschema).
With --dump TOPIC, also every message of that topic (log_time and decoded JSON).
Images (foxglove.CompressedImage) are checked to be PNG and their IHDR size is reported.
With --official-schemas FILE (a JSON object of Foxglove's own JSON Schemas by name, from the
@foxglove/schemas package), every foxglove.* channel also reports whether its schema declares the
same fields, types and required list as Foxglove's, and how many messages fail Foxglove's schema."""
import argparse
import base64
import json
import struct
import sys

import jsonschema
from mcap.reader import make_reader


def png_size(data):
    if data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR":
        return None
    return list(struct.unpack(">II", data[16:24]))


def structure(schema):
    """A JSON Schema without its prose (title, description, comments): what a reader relies on."""
    if isinstance(schema, dict):
        return {k: structure(v) for k, v in schema.items()
                if k not in ("title", "description", "$comment", "$schema")}
    if isinstance(schema, list):
        return [structure(v) for v in schema]
    return schema


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("file")
    ap.add_argument("--dump", action="append", default=[])
    ap.add_argument("--official-schemas")
    args = ap.parse_args()
    official = {}
    if args.official_schemas:
        with open(args.official_schemas) as f:
            official = {name: s for name, s in json.load(f).items() if name.startswith("foxglove.")}
    out = {"channels": {}, "schemas": {}, "metadata": {}, "dump": {}}
    with open(args.file, "rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        out["profile"] = header.profile
        out["library"] = header.library
        summary = reader.get_summary()
        out["summary_message_count"] = summary.statistics.message_count if summary and summary.statistics else None
        for md in reader.iter_metadata():
            out["metadata"][md.name] = dict(md.metadata)
        validators = {}
        official_validators = {}  # schema id -> (validator of Foxglove's schema, same structure?)
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            out["schemas"][schema.name] = schema.encoding
            c = out["channels"].setdefault(channel.topic, {
                "schema": schema.name, "schema_encoding": schema.encoding,
                "message_encoding": channel.message_encoding, "count": 0, "invalid": 0,
                "first_error": None, "log_times_ascending": True, "publish_equals_log": True,
                "first_log_time": message.log_time, "last_log_time": message.log_time, "images": []})
            if schema.id not in validators:
                s = json.loads(schema.data)
                cls = jsonschema.validators.validator_for(s)
                cls.check_schema(s)
                validators[schema.id] = cls(s)
                if schema.name in official:
                    o = official[schema.name]
                    official_validators[schema.id] = (jsonschema.validators.validator_for(o)(o),
                                                      structure(s) == structure(o))
            c["count"] += 1
            if message.log_time < c["last_log_time"]:
                c["log_times_ascending"] = False
            c["last_log_time"] = message.log_time
            if message.publish_time != message.log_time:
                c["publish_equals_log"] = False
            doc = json.loads(message.data)
            if schema.id in official_validators:
                validator, matches = official_validators[schema.id]
                c["official_schema_matches"] = matches
                failed = any(True for _ in validator.iter_errors(doc))
                c["official_invalid"] = c.get("official_invalid", 0) + int(failed)
            errors = list(validators[schema.id].iter_errors(doc))
            if errors:
                c["invalid"] += 1
                if c["first_error"] is None:
                    c["first_error"] = errors[0].message
            if schema.name == "foxglove.CompressedImage" and not errors:
                size = png_size(base64.b64decode(doc["data"]))
                c["images"].append({"format": doc["format"], "size": size,
                                    "stamp_ns": doc["timestamp"]["sec"] * 10**9 + doc["timestamp"]["nsec"]})
            if channel.topic in args.dump:
                out["dump"].setdefault(channel.topic, []).append({"log_time": message.log_time, "message": doc})
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
