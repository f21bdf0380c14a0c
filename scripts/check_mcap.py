#!/usr/bin/env python3
"""Check an MCAP file written by cooparm with an independent reader.

Usage: scripts/check_mcap.py FILE.mcap [--expect-topic TOPIC ...] [--layout LAYOUT.json]

Uses the PyPI packages `mcap` and `jsonschema` (`pip install mcap
jsonschema`). Checks, with CRC validation on:

- the file reads from start to end (linear pass, chunk and data CRCs) and its
  summary agrees with the messages found (per-channel counts);
- every channel has a `jsonschema` schema that is a valid JSON Schema, and
  `json` messages that each decode as a JSON object valid against its
  channel's schema;
- log time equals publish time, and a message's own `timestamp`
  {sec, nsec} equals its log time;
- log times never decrease within a channel;
- the joint states are on a channel with the schema `foxglove.JointStates`
  whose messages name their joints;
- `config.toml` and `robot.urdf` are attached;
- with `--layout`, every Plot path of the Foxglove layout
  (`/topic.field.sub[3]`) resolves to a number in the file's first message on
  that topic.

Prints one line per channel (topic, schema, count, first and last time) and
exits non-zero on the first kind of problem found, listing all problems.
"""

import argparse
import json
import re
import sys

try:
    import jsonschema
    from mcap.reader import NonSeekingReader, make_reader
except ImportError as e:  # pragma: no cover - environment problem
    print(f"check_mcap: the Python package '{e.name}' is not installed (pip install mcap jsonschema)",
          file=sys.stderr)
    sys.exit(2)

# Schema violations reported per channel at most; the count of the rest follows.
MAX_VIOLATIONS_SHOWN = 5


def resolve(value, path):
    """Follows a Foxglove message path such as `right.error_norm` or `min[1]`."""
    for part in re.findall(r"[^.\[\]]+|\[\d+\]", path):
        if part.startswith("["):
            value = value[int(part[1:-1])]
        else:
            value = value[part]
    return value


def schema_validator(name, data):
    """The validator of a channel's JSON Schema, or a problem (str) when the
    schema is not JSON or not a valid JSON Schema."""
    try:
        schema = json.loads(data)
        cls = jsonschema.validators.validator_for(schema)
        cls.check_schema(schema)
    except ValueError as e:
        return f"schema {name} is not JSON ({e})"
    except jsonschema.exceptions.SchemaError as e:
        return f"schema {name} is not a valid JSON Schema ({e.message})"
    return cls(schema)


def violations(validator, value):
    """Each way `value` violates the schema, as `/json/pointer: message`."""
    return [f"/{'/'.join(str(p) for p in e.absolute_path)}: {e.message}"
            for e in sorted(validator.iter_errors(value), key=lambda e: list(map(str, e.absolute_path)))]


def check(path, expect_topics, layout=None):
    problems = []
    first_message = {}
    counts = {}
    first_last = {}
    schemas = {}
    validators = {}
    violating = {}
    last_time = {}
    joint_state_topics = []

    with open(path, "rb") as f:
        reader = NonSeekingReader(f, validate_crcs=True)
        for schema, channel, message in reader.iter_messages():
            topic = channel.topic
            if topic not in counts:
                counts[topic] = 0
                if schema is None:
                    problems.append(f"{topic}: no schema")
                else:
                    schemas[topic] = schema.name
                    if schema.encoding != "jsonschema":
                        problems.append(f"{topic}: schema encoding {schema.encoding!r}, expected 'jsonschema'")
                    v = schema_validator(schema.name, schema.data)
                    if isinstance(v, str):
                        problems.append(f"{topic}: {v}")
                    else:
                        validators[topic] = v
                    if schema.name == "foxglove.JointStates":
                        joint_state_topics.append(topic)
                if channel.message_encoding != "json":
                    problems.append(f"{topic}: message encoding {channel.message_encoding!r}, expected 'json'")
            counts[topic] += 1
            t = message.log_time
            first_last.setdefault(topic, [t, t])[1] = t
            if message.publish_time != t:
                problems.append(f"{topic}: publish time {message.publish_time} != log time {t}")
            if t < last_time.get(topic, 0):
                problems.append(f"{topic}: log time goes back to {t} ns")
            last_time[topic] = t
            try:
                value = json.loads(message.data)
            except ValueError as e:
                problems.append(f"{topic}: message {counts[topic]} is not JSON ({e})")
                continue
            if not isinstance(value, dict):
                problems.append(f"{topic}: message {counts[topic]} is not a JSON object")
                continue
            first_message.setdefault(topic, value)
            if topic in validators:
                found = violations(validators[topic], value)
                if found:
                    n = violating.setdefault(topic, 0)
                    violating[topic] = n + 1
                    if n < MAX_VIOLATIONS_SHOWN:
                        problems.append(f"{topic}: message {counts[topic]} violates schema "
                                        f"{schemas[topic]}: {'; '.join(found)}")
            stamp = value.get("timestamp")
            if stamp is not None:
                try:
                    ns = int(stamp["sec"]) * 1_000_000_000 + int(stamp["nsec"])
                except (KeyError, TypeError, ValueError):
                    problems.append(f"{topic}: bad timestamp {stamp!r}")
                else:
                    if ns != t:
                        problems.append(f"{topic}: timestamp {ns} ns != log time {t} ns")
            if schemas.get(topic) == "foxglove.JointStates":
                joints = value.get("joints")
                if not isinstance(joints, list) or not joints or not all(
                    isinstance(j, dict) and isinstance(j.get("name"), str) for j in joints
                ):
                    problems.append(f"{topic}: joints without names")

    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        if summary is None:
            problems.append("no summary section (the file was not finished)")
        else:
            if summary.statistics is not None:
                by_id = {cid: ch.topic for cid, ch in summary.channels.items()}
                for cid, n in summary.statistics.channel_message_counts.items():
                    topic = by_id.get(cid, f"#{cid}")
                    if counts.get(topic, 0) != n:
                        problems.append(f"{topic}: summary says {n} messages, read {counts.get(topic, 0)}")
        attachments = [a.name for a in reader.iter_attachments()]
    for name in ("config.toml", "robot.urdf"):
        if name not in attachments:
            problems.append(f"attachment {name} missing (found {attachments})")
    if not joint_state_topics:
        problems.append("no channel with schema foxglove.JointStates")
    if layout is not None:
        with open(layout, encoding="utf-8") as f:
            panels = json.load(f).get("configById", {})
        for panel, config in panels.items():
            for p in config.get("paths", []) if isinstance(config, dict) else []:
                topic, _, field = p.get("value", "").partition(".")
                if topic not in first_message:
                    problems.append(f"layout {panel}: topic {topic} is not in the file")
                    continue
                try:
                    v = resolve(first_message[topic], field)
                except (KeyError, IndexError, TypeError, ValueError):
                    problems.append(f"layout {panel}: path {p.get('value')} does not resolve")
                    continue
                if not isinstance(v, (int, float)) or isinstance(v, bool):
                    problems.append(f"layout {panel}: path {p.get('value')} is not a number ({v!r})")
    for topic, n in violating.items():
        if n > MAX_VIOLATIONS_SHOWN:
            problems.append(f"{topic}: {n} messages violate schema {schemas[topic]} in all")
    for topic in expect_topics:
        if counts.get(topic, 0) == 0:
            problems.append(f"expected topic {topic} has no messages")

    for topic in sorted(counts):
        a, b = first_last[topic]
        print(f"{topic:40s} {schemas.get(topic, '?'):24s} {counts[topic]:8d}  {a / 1e9:10.4f} s .. {b / 1e9:10.4f} s")
    print(f"attachments: {', '.join(attachments) or 'none'}")
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file")
    parser.add_argument("--expect-topic", action="append", default=[], help="a topic that must have messages")
    parser.add_argument("--layout", help="a Foxglove layout whose Plot paths must resolve in the file")
    args = parser.parse_args()
    try:
        problems = check(args.file, args.expect_topic, args.layout)
    except Exception as e:  # a reader error is a failed check, with its reason
        print(f"check_mcap: {args.file}: cannot read: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    if problems:
        for p in problems:
            print(f"check_mcap: {args.file}: {p}", file=sys.stderr)
        return 1
    print(f"check_mcap: {args.file}: OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
