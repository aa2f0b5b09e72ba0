#!/usr/bin/env python3
"""The layers depend one way: core <- hw <- app <- node and tools (docs/architecture.md).

  check_layers.py SOURCE_DIR OBJECT...

1. By the includes: no file of src/core/, nor any header it includes (transitively),
   reaches maglev/hw_sim.h, maglev/hw_socketcan.h, maglev/cansock.h, the CAN protocol
   (maglev/proto/) or an application header (maglev/app/); src/proto/ (the message table
   and codec the backend and the emulator share) reaches no backend and no application
   header; nothing in src/hw/ reaches an application header.
   Every header under include/maglev/ that is not a backend's, the protocol's or the
   application's follows the core's rule too (a header no core file includes yet).
2. By the symbols: among the objects given (the core's, the backends' and the application
   layer's), no two files call each other in a loop: the graph "file A uses a symbol file
   B defines" (nm: A's undefined symbols, B's defined ones, weak and common included) has
   no cycle; and the uses go one way: a core object uses nothing a backend (but hw.c, the
   backend interface's common part), the protocol or the application defines; a backend
   or the protocol nothing the application defines. (Calls through an ops table are not
   symbols: the interface is what the includes check.)
Each violation is printed with the include chain or the cycle; exit status 1 when any.
"""
import os
import re
import subprocess
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+["<](maglev/[^">]+)[">]', re.M)
BACKENDS = ("maglev/hw_sim.h", "maglev/hw_socketcan.h", "maglev/cansock.h")


def includes(path):
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return INCLUDE.findall(f.read())
    except OSError:
        return []


def closure(src_dir, start):
    """{header: the chain of files that reaches it} of everything start includes."""
    seen = {}
    todo = [(h, [start, h]) for h in includes(start)]
    while todo:
        h, chain = todo.pop()
        if h in seen:
            continue
        seen[h] = chain
        for h2 in includes(os.path.join(src_dir, "include", h)):
            todo.append((h2, chain + [h2]))
    return seen


def check_includes(src_dir):
    bad = []
    checked = 0
    app = lambda h: h.startswith("maglev/app/")
    proto = lambda h: h.startswith("maglev/proto/")
    core_rule = lambda h: h in BACKENDS or app(h) or proto(h)
    inc = os.path.join(src_dir, "include", "maglev")
    core_headers = [os.path.join(inc, n) for n in sorted(os.listdir(inc))
                    if n.endswith(".h") and "maglev/" + n not in BACKENDS]
    for layer, forbidden in (("src/core", core_rule), ("include/maglev", core_rule),
                             ("src/proto", lambda h: h in BACKENDS or app(h)),
                             ("src/hw", app)):
        d = os.path.join(src_dir, layer)
        paths = core_headers if layer == "include/maglev" else [
            os.path.join(d, n) for n in sorted(os.listdir(d)) if n.endswith((".c", ".h"))]
        for path in paths:
            checked += 1
            for h, chain in sorted(closure(src_dir, path).items()):
                if forbidden(h):
                    rel = [os.path.relpath(chain[0], src_dir)] + chain[1:]
                    bad.append("%s reaches %s: %s" % (rel[0], h, " -> ".join(rel)))
    return checked, bad


def symbols(obj):
    """(defined text symbols, undefined symbols) of an object file."""
    out = subprocess.run(["nm", obj], capture_output=True, text=True, check=True).stdout
    defined, undefined = set(), set()
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0] == "U":
            undefined.add(parts[1])
        elif len(parts) == 3 and parts[1] in ("T", "D", "R", "B", "W", "V", "C", "G", "S"):
            defined.add(parts[2])
    return defined, undefined


def module(obj):
    base = os.path.basename(obj)
    return re.sub(r"\.(c|cpp)\.o$|\.o$", "", base)


def layer(obj):
    """core, hw, proto or app, from the object's path (CMake keeps the source's); the
    backend interface's common part (hw.c) counts as the core's."""
    p = obj.replace(os.sep, "/")
    for name in ("core", "proto", "app"):
        if "/src/%s/" % name in p:
            return name
    if "/src/hw/" in p:
        return "core" if module(obj) == "hw" else "hw"
    return "other"


# the layers each layer may not use (by symbols)
FORBIDDEN_USES = {"core": {"hw", "proto", "app"}, "proto": {"hw", "app"}, "hw": {"app"}}


def cycles(graph):
    """Strongly connected components of more than one node (Tarjan), each sorted."""
    index, low, on, stack, out = {}, {}, set(), [], []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def check_symbols(objs, sym=symbols):
    defs, undefs, layers = {}, {}, {}
    for o in objs:
        m = module(o)
        d, u = sym(o)
        defs[m] = d
        undefs[m] = u
        layers[m] = layer(o)
    owner = {}
    for m, d in defs.items():
        for s in d:
            owner[s] = m
    graph = {m: {owner[s] for s in u if s in owner and owner[s] != m} for m, u in undefs.items()}
    bad = []
    for comp in cycles(graph):
        calls = []
        for a in comp:
            for b in comp:
                if b in graph[a]:
                    names = sorted(s for s in undefs[a] if owner.get(s) == b)
                    calls.append("%s calls %s (%s)" % (a, b, ", ".join(names[:3])))
        bad.append("a loop among %s: %s" % (", ".join(comp), "; ".join(calls)))
    for a in sorted(graph):
        for b in sorted(graph[a]):
            if layers[b] in FORBIDDEN_USES.get(layers[a], ()):
                names = sorted(s for s in undefs[a] if owner.get(s) == b)
                bad.append("%s (%s) uses %s (%s): %s" % (a, layers[a], b, layers[b],
                                                         ", ".join(names[:3])))
    return len(objs), graph, bad


def self_test():
    """The checks find what they look for: a forbidden header two includes away, a loop of
    calls (so that a pass below means something)."""
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        for sub in ("include/maglev/app", "src/core", "src/hw", "src/proto"):
            os.makedirs(os.path.join(d, sub))
        files = {"include/maglev/a.h": '#include "maglev/b.h"\n',
                 "include/maglev/b.h": '#include "maglev/hw_sim.h"\n',
                 "include/maglev/hw_sim.h": "", "include/maglev/app/x.h": "",
                 "src/core/k.c": '#include "maglev/a.h"\n',
                 "src/core/m.c": '#include <maglev/hw_sim.h>\n',
                 "src/hw/h.c": '#include "maglev/app/x.h"\n'}
        for rel, text in files.items():
            with open(os.path.join(d, rel), "w") as f:
                f.write(text)
        _, bad = check_includes(d)
    want = ["src/core/k.c reaches maglev/hw_sim.h: src/core/k.c -> maglev/a.h -> maglev/b.h -> "
            "maglev/hw_sim.h", "src/core/m.c reaches maglev/hw_sim.h: src/core/m.c -> "
            "maglev/hw_sim.h", "src/hw/h.c reaches maglev/app/x.h: src/hw/h.c -> maglev/app/x.h",
            "include/maglev/a.h reaches maglev/hw_sim.h: include/maglev/a.h -> maglev/b.h -> "
            "maglev/hw_sim.h", "include/maglev/b.h reaches maglev/hw_sim.h: include/maglev/b.h"
            " -> maglev/hw_sim.h"]
    found = cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()})
    # a core object using the simulated rig's function: the wrong way, without a loop
    fake = {"x/src/core/loop.c.o": ({"loop_cycle"}, {"hw_sim_set_faults", "hw_read"}),
            "x/src/hw/hw.c.o": ({"hw_read"}, set()),
            "x/src/hw/hw_sim.c.o": ({"hw_sim_set_faults"}, {"hw_read"})}
    _, _, wrong_way = check_symbols(sorted(fake), sym=lambda o: fake[o])
    ok = (sorted(bad) == sorted(want) and found == [["a", "b", "c"]] and
          wrong_way == ["loop (core) uses hw_sim (hw): hw_sim_set_faults"])
    if not ok:
        print("FAIL self-test: includes %s, cycles %s, uses %s" % (bad, found, wrong_way))
    return ok


def main():
    if not self_test():
        return 1
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    src_dir = sys.argv[1]
    # CTest hands a generator expression's list over as one ;-separated argument
    objs = [o for a in sys.argv[2:] for o in a.split(";") if o]
    n_files, bad_inc = check_includes(src_dir)
    n_objs, graph, bad_sym = check_symbols(objs)
    for b in bad_inc + bad_sym:
        print("FAIL " + b)
    edges = sum(len(v) for v in graph.values())
    print("includes of %d files of src/core, include/maglev, src/proto and src/hw; uses "
          "between %d objects (%d edges)"
          % (n_files, n_objs, edges))
    if n_files < 20 or n_objs < 20:
        print("FAIL expected the core's and the backends' files and objects")
        return 1
    return 1 if bad_inc or bad_sym else 0


if __name__ == "__main__":
    sys.exit(main())
