#!/usr/bin/env python3
"""Checks assets/scenarios/scenario.schema.json against the scenario files.

An independent description of the format next to the C++ loader, so each
checks the other:
  1. the schema is a valid JSON Schema (draft 2020-12);
  2. every scenario in assets/scenarios/ and tests/data/scenarios/ (all of
     which the loader accepts, see scenario_loader_test.cc) validates;
  3. the loader's own table of keys (kFormat in app/scenario_reader.cc, which
     its unknown-key check and --set use) names the same keys as the schema,
     and tests/data/scenarios/full.json, which the loader accepts, sets each;
  4. each malformed scenario in tests/app/malformed/ that cases.tsv marks
     "rejects" fails the schema, each marked "accepts" (a check that needs the
     robot, the file system or a second field) passes it.

Usage: validate_schema.py SOURCE_ROOT. Exit 0 when everything holds.
Needs python3-jsonschema (scripts/bootstrap.sh installs it).
"""

import json
import re
import sys
from pathlib import Path

try:
    import jsonschema
except ImportError:
    sys.exit("validate_schema.py: needs the jsonschema module (Debian: python3-jsonschema, "
             "installed by scripts/bootstrap.sh)")


def strip_comments(text):
    """Removes // and /* */ comments outside strings (the loader allows them)."""
    out = []
    i, n = 0, len(text)
    in_string = False
    while i < n:
        c = text[i]
        if in_string:
            out.append(c)
            if c == "\\" and i + 1 < n:
                out.append(text[i + 1])
                i += 1
            elif c == '"':
                in_string = False
        elif c == '"':
            in_string = True
            out.append(c)
        elif text.startswith("//", i):
            end = text.find("\n", i)
            i = n if end < 0 else end
            continue
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            if end < 0:
                raise ValueError("unterminated /* comment")
            out.append(" ")
            i = end + 2
            continue
        else:
            out.append(c)
        i += 1
    return "".join(out)


def load(path):
    return json.loads(strip_comments(path.read_text()))


def resolve(schema, node):
    while isinstance(node, dict) and "$ref" in node and node["$ref"].startswith("#/"):
        target = schema
        for part in node["$ref"][2:].split("/"):
            target = target[part]
        merged = dict(target)
        merged.update({k: v for k, v in node.items() if k != "$ref"})
        node = merged
    return node


def schema_keys(schema, node, prefix, out):
    """Key paths the schema allows: a.b, arrays as a[], free keys as *."""
    node = resolve(schema, node)
    if not isinstance(node, dict):
        return
    for key, sub in node.get("properties", {}).items():
        if sub is False:
            continue
        path = f"{prefix}.{key}" if prefix else key
        out.add(path)
        schema_keys(schema, sub, path, out)
    if isinstance(node.get("additionalProperties"), dict):
        out.add(f"{prefix}.*")
        schema_keys(schema, node["additionalProperties"], f"{prefix}.*", out)
    items = resolve(schema, node.get("items"))
    if isinstance(items, dict) and ("properties" in items or "additionalProperties" in items):
        schema_keys(schema, items, f"{prefix}[]", out)


def document_keys(value, prefix, out, free_keys):
    if isinstance(value, dict):
        for key, sub in value.items():
            name = "*" if prefix in free_keys else key
            path = f"{prefix}.{name}" if prefix else name
            out.add(path)
            document_keys(sub, path, out, free_keys)
    elif isinstance(value, list):
        for sub in value:
            if isinstance(sub, dict):
                document_keys(sub, f"{prefix}[]", out, free_keys)


def format_keys(node, prefix, out):
    """Key paths of the loader's kFormat table, in the notation of schema_keys."""
    if isinstance(node, dict):
        for key, sub in node.items():
            path = f"{prefix}.{key}" if prefix else key
            out.add(path)
            format_keys(sub, path, out)
    elif isinstance(node, list):
        format_keys(node[0], f"{prefix}[]", out)


def loader_format(root):
    source = (root / "app/scenario_reader.cc").read_text()
    match = re.search(r'kFormat = R"\((.*?)\)";', source, re.DOTALL)
    if not match:
        raise ValueError("app/scenario_reader.cc: no kFormat table found")
    return json.loads(match.group(1))


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    root = Path(sys.argv[1])
    schema_path = root / "assets/scenarios/scenario.schema.json"
    schema = json.loads(schema_path.read_text())
    validator_class = jsonschema.Draft202012Validator
    validator_class.check_schema(schema)
    validator = validator_class(schema)
    failures = []

    scenarios = sorted(p for p in (root / "assets/scenarios").glob("*.json")
                       if not p.name.endswith(".schema.json"))
    scenarios += sorted((root / "tests/data/scenarios").glob("*.json"))
    for path in scenarios:
        errors = sorted(validator.iter_errors(load(path)), key=lambda e: list(e.absolute_path))
        for error in errors:
            pointer = "/" + "/".join(str(p) for p in error.absolute_path)
            failures.append(f"{path.relative_to(root)}: {pointer}: {error.message}")
    print(f"{len(scenarios)} scenario files checked against the schema")

    allowed = set()
    schema_keys(schema, schema, "", allowed)
    known = set()
    format_keys(loader_format(root), "", known)
    for path in sorted(allowed - known):
        failures.append(f"the schema allows {path}, the loader's kFormat table does not")
    for path in sorted(known - allowed):
        failures.append(f"the loader's kFormat table has {path}, the schema does not")
    print(f"{len(known)} keys in the loader's table" + (", the same as the schema's" if known == allowed else ""))

    used = set()
    document_keys(load(root / "tests/data/scenarios/full.json"), "", used, {"expect"})
    for path in sorted(allowed - used):
        failures.append(f"tests/data/scenarios/full.json does not set {path}, which the schema allows")
    for path in sorted(used - allowed):
        failures.append(f"tests/data/scenarios/full.json sets {path}, which the schema does not know")
    print(f"{len(allowed)} schema keys, all set in full.json" if allowed <= used else
          f"{len(allowed - used)} schema keys missing from full.json")

    malformed = root / "tests/app/malformed"
    cases = 0
    for line in (malformed / "cases.tsv").read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        name, field, _message, verdict = line.split("\t")
        path = malformed / name
        cases += 1
        if verdict == "unparsable":
            try:
                load(path)
                failures.append(f"{name}: marked unparsable, but it parses")
            except ValueError:
                pass
            continue
        rejected = not validator.is_valid(load(path))
        if verdict == "rejects" and not rejected:
            failures.append(f"{name}: the schema accepts it, but the loader rejects it at {field}")
        elif verdict == "accepts" and rejected:
            failures.append(f"{name}: marked as beyond the schema, but the schema rejects it: "
                            f"{jsonschema.exceptions.best_match(validator.iter_errors(load(path))).message}")
    print(f"{cases} malformed scenarios checked against the schema's verdict")

    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
