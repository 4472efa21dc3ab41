"""MkDocs hook: the configuration reference, generated at build time from what the scripts compose.

Every primary config of ``conf/`` is composed as its script composes it (Hydra, with the package's dataclass
defaults registered in the ConfigStore), flattened to dotted keys, and written as one table per script: key, default
and the comment the YAML gives the key (in the primary config or in the group's option file). The page
``reference/configuration.md`` holds the marker ``<!-- config-reference -->`` that this table replaces, so the
reference cannot drift from the configs.
"""

from __future__ import annotations

import re
from pathlib import Path

MARKER = "<!-- config-reference -->"
ROOT = Path(__file__).resolve().parents[2]
CONF = ROOT / "conf"
#: Primary configs whose mandatory keys (``???``) are set to a placeholder so that they compose.
MANDATORY = {"evaluate": ["run_dir=RUN"], "transfer": ["run_dir=RUN"],
             "recognize": ["run=RUN", "images=DIR"]}
COMMENT = re.compile(r"^(\s*)([A-Za-z_][\w]*):(.*?)\s#\s?(.*)$")
KEY = re.compile(r"^(\s*)([A-Za-z_][\w]*):")


def yaml_comments(path: Path) -> dict[str, str]:
    """Dotted key -> the inline comment of its line (and of the comment lines right below it, indented further)."""
    out, stack, last = {}, [], None
    for line in path.read_text().splitlines():
        if line.strip().startswith("#") and last is not None and out.get(last) is not None:
            out[last] += " " + line.strip().lstrip("#").strip()
            continue
        match = KEY.match(line)
        if not match or line.strip().startswith("-"):
            last = None
            continue
        indent, key = len(match.group(1)), match.group(2)
        stack = [(i, k) for i, k in stack if i < indent] + [(indent, key)]
        dotted = ".".join(k for _, k in stack)
        comment = COMMENT.match(line)
        out[dotted] = comment.group(4).strip() if comment else None
        last = dotted
    return {k: v for k, v in out.items() if v}


def flatten(node, prefix: str = "") -> dict:
    if isinstance(node, dict) and node and "_target_" not in node:
        out = {}
        for key, value in node.items():
            out.update(flatten(value, f"{prefix}{key}."))
        return out
    return {prefix[:-1]: node}


def compose(name: str) -> dict:
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from omegaconf import OmegaConf

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = hydra_compose(config_name=name, overrides=MANDATORY.get(name, []))
    plain = OmegaConf.to_container(cfg, resolve=False)
    plain.pop("hydra", None)
    return plain


def register_every_default() -> None:
    """Import what the scripts import, so every dataclass-backed group and task default is in the ConfigStore."""
    import prlearn.config.learning  # noqa: F401
    import prlearn.tasks.coi_bias  # noqa: F401
    import prlearn.tasks.graph_recognition  # noqa: F401
    import prlearn.tasks.pose  # noqa: F401
    import prlearn.tasks.repeatability  # noqa: F401
    import prlearn.tasks.sfs  # noqa: F401


def group_comments() -> dict[str, str]:
    """Comments of every config group file (``conf/<group>/<option>.yaml``), keyed by ``<group>.<key>``."""
    out = {}
    for path in sorted(CONF.glob("*/*.yaml")):
        if path.parent.name in ("experiment", "hydra"):
            continue
        out.update({f"{path.parent.name}.{k}": v for k, v in yaml_comments(path).items()})
    return out


def value(v) -> str:
    text = "`null`" if v is None else f"`{v}`"
    return text.replace("|", "\\|") if len(text) < 90 else text[:86].replace("|", "\\|") + " ...`"


def table(name: str, comments: dict[str, str]) -> str:
    flat = flatten(compose(name))
    own = yaml_comments(CONF / f"{name}.yaml")
    rows = ["| key | default | meaning |", "| --- | --- | --- |"]
    for key, default in flat.items():
        meaning = own.get(key) or comments.get(key) or ""
        required = any(o.startswith(f"{key}=") for o in MANDATORY.get(name, []))
        rows.append(f"| `{key}` | {'required' if required else value(default)} | {meaning.replace('|', '/')} |")
    head = next((line.lstrip("# ") for line in (CONF / f"{name}.yaml").read_text().splitlines()
                 if line.startswith("#")), "")
    return f"### `{name}`\n\n`{head}`\n\n" + "\n".join(rows) + "\n"


def reference() -> str:
    register_every_default()
    comments = group_comments()
    names = sorted(p.stem for p in CONF.glob("*.yaml"))
    return "\n".join(table(name, comments) for name in names)


def on_page_markdown(markdown: str, page, config, files) -> str:
    if MARKER not in markdown:
        return markdown
    return markdown.replace(MARKER, reference())
