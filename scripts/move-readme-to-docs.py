"""Move the README's long sections into docs/ verbatim (issue 31 item 5);
only link targets are rewritten (relative paths get ../, anchors to moved
headings point at their new file). Whole `## ` sections move, in README
order; the README keeps the intro, Two commands, a Documentation map, How
it works and Timings.

    python3 scripts/move-readme-to-docs.py .

Run once on a README that still has every section (e.g. after merging other
branches' edits into the pre-move README): it stops on a section it does
not know, and overwrites the docs/ pages it writes."""
import re, sys, os
os.chdir(sys.argv[1])
text = open("README.md").read()
lines = text.split("\n")
# split into level-2 sections, respecting code fences
sections = []  # (title, [lines])
cur_title, cur = None, []
fence = False
for ln in lines:
    if ln.startswith("```"):
        fence = not fence
    if not fence and ln.startswith("## "):
        sections.append((cur_title, cur))
        cur_title, cur = ln[3:].strip(), [ln]
    else:
        cur.append(ln)
sections.append((cur_title, cur))
E = "experiments-and-outputs.md"; P = "sweeps-prediction-planning.md"; C = "cli.md"; R = "real-logs.md"; D = "development.md"
where = {
    "What you get": E,
    "Model files, analyse and fit": C,
    "Python": C,
    "Learner states, merging, shards and Slurm": C,
    "Results on the shipped experiments": E,
    "Learning curves and grids": E,
    "Worlds that move (rapier2d) and the 2D camera": E,
    "Learning from minutes": E,
    "Robot speed and sensor noise": E,
    "Invariance sweeps (Section VI)": P,
    "Prediction": P,
    "Planning and servoing": P,
    "Real robot logs": R,
    "Continuous commands": P,
    "Learner speed": C,
    "Writing your own scenario": E,
    "Using the learner on your own data": C,
    "Tests": D,
    "Layout": D,
}
keep = {None, "Two commands", "How it works", "Timings"}
titles = [t for t, _ in sections]
for t in titles:
    assert t in where or t in keep, f"unassigned section {t!r}"
for t in where:
    assert t in titles, f"no section {t!r}"

def slug(h):
    s = h.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")

# which file holds each heading's anchor
anchor_file = {}
for t, body in sections:
    f = where.get(t, "README.md")
    fence = False
    for ln in body:
        if ln.startswith("```"):
            fence = not fence
        if not fence and re.match(r"#{1,6} ", ln):
            anchor_file.setdefault(slug(re.sub(r"^#+ ", "", ln)), f)

def fix_links(body, f):
    out = []
    fence = False
    for ln in body:
        if ln.startswith("```"):
            fence = not fence
            out.append(ln); continue
        if fence:
            out.append(ln); continue
        def rep(m):
            target = m.group(2)
            if re.match(r"[a-z]+:", target):
                return m.group(0)
            if target.startswith("#"):
                tf = anchor_file.get(target[1:])
                if tf is None:
                    print("WARN unknown anchor", target, "in", f, file=sys.stderr)
                    return m.group(0)
                if tf == f:
                    return m.group(0)
                if f == "README.md":
                    new = f"docs/{tf}{target}"
                elif tf == "README.md":
                    new = f"../README.md{target}"
                else:
                    new = f"{tf}{target}"
                return f"{m.group(1)}({new})"
            if f == "README.md":
                return m.group(0)
            if target.startswith("docs/"):
                return f"{m.group(1)}({target[5:]})"
            return f"{m.group(1)}(../{target})"
        ln = re.sub(r"(\]|\]\s)\(([^)\s]+)\)", rep, ln)
        out.append(ln)
    return out

docs = {E: ["# Experiments and their outputs", ""], P: ["# Invariance sweeps, prediction, planning, continuous commands", ""], C: ["# The command line, model files, states and the library", ""],
        R: ["# Real robot logs", ""], D: ["# Development: tests and layout", ""]}
intro = ("Moved from the README. For every configuration key see "
         "[config-keys.md](config-keys.md) (`diffeolab config keys`); the decision "
         "rules are in [decision-rules.md](decision-rules.md).")
for k in docs:
    docs[k] += [intro, ""]
readme = []
for t, body in sections:
    if t in where:
        f = where[t]
        b = fix_links(body, f)
        while b and b[-1] == "":
            b = b[:-1]
        docs[f] += b + [""]
    else:
        readme += fix_links(body, "README.md")
        if t == "Two commands":
            # the map goes after the two commands
            while readme and readme[-1] == "":
                readme.pop()
            readme += ["", "## Documentation", "",
                "- [Experiments and their outputs](docs/experiments-and-outputs.md): what a run writes, the shipped results, learning curves, moving worlds, learning from minutes, robot speed and sensor noise, writing your own scenario.",
                "- [Invariance sweeps, prediction, planning, continuous commands](docs/sweeps-prediction-planning.md): Section VI sweeps, prediction with uncertainty, planning and servoing, continuous commands.",
                "- [Real robot logs](docs/real-logs.md): CARMEN, BreezySLAM and ROS 2 bags, and your own logs.",
                "- [The command line](docs/cli.md): model files, `analyse` and `fit`, Python, learner states, merging, shards and Slurm, your own data, learner speed.",
                "- [Configuration keys](docs/config-keys.md): every key with its type, default, valid range and meaning (also `diffeolab config keys [SECTION]`).",
                "- [Decision rules](docs/decision-rules.md): how a run decides the command structure.",
                "- [Development](docs/development.md): tests and the source layout.",
                "- `diffeolab --help` and `diffeolab COMMAND --help`: every flag.", ""]
open("README.md", "w").write("\n".join(readme).rstrip("\n") + "\n")
for f, body in docs.items():
    open(os.path.join("docs", f), "w").write("\n".join(body).rstrip("\n") + "\n")
print({f: len(b) for f, b in docs.items()}, len(readme))
