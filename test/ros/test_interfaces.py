"""The bench's interfaces as the running master has them, against the user guide's
reference tables (docs/user-guide.md, "Reference"): every topic, service, action and
parameter of the bench is in the guide, and everything the guide lists is there. Used by
test_services.py (one bench for both)."""
import os
import re

import rosgraph
import rospy

GUIDE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "docs",
                     "user-guide.md")
# roscpp's and rospy's own, on every node
OWN = re.compile(r"/(get_loggers|set_logger_level)$|^/rosout$|^/clock$")


def _expand(name):
    """a/{b,c} -> a/b, a/c"""
    m = re.search(r"\{([^}]*)\}", name)
    if not m:
        return [name]
    return [x for part in m.group(1).split(",")
            for x in _expand(name[:m.start()] + part + name[m.end():])]


def guide_names(section, column=1):
    """The names in a column (1: the first) of the guide's table under `### section`."""
    with open(GUIDE) as f:
        text = f.read()
    m = re.search(r"^### %s\b.*?\n(.*?)(?=^#)" % re.escape(section), text + "\n#", re.S | re.M)
    if not m:
        raise AssertionError("the guide has no section %r" % section)
    names = set()
    for line in m.group(1).splitlines():
        if not line.startswith("| `"):
            continue
        first = line.split("|")[column]
        for tok in re.findall(r"`([^`]+)`", first):
            if " " in tok:  # (a frame pair, not a name)
                continue
            names.update(_expand(tok))
    return names


def resolve(ns, name):
    return name if name.startswith("/") else ns + "/" + name


def master_interfaces(node):
    """The topics (published or subscribed) and services of node, as the master has them."""
    pubs, subs, srvs = rosgraph.Master("/test_interfaces").getSystemState()
    topics = {t for t, nodes in pubs + subs if node in nodes}
    services = {s for s, nodes in srvs if node in nodes}
    return {t for t in topics if not OWN.search(t)}, {s for s in services if not OWN.search(s)}


def check(test, ns="/maglev", node="/maglev/maglev_node"):
    topics, services = master_interfaces(node)
    want_topics = {resolve(ns, n) for n in guide_names("Topics")}
    want_services = {resolve(ns, n) for n in guide_names("Services")}
    test.assertEqual(sorted(topics - want_topics), [], "topics missing from the guide")
    test.assertEqual(sorted(want_topics - topics), [], "topics in the guide the bench lacks")
    test.assertEqual(sorted(services - want_services), [], "services missing from the guide")
    test.assertEqual(sorted(want_services - services), [],
                     "services in the guide the bench lacks")
    # parameters: the node's own (~) that are set, and the bench's namespaces
    params = rospy.get_param_names()
    private = {p[len(node) + 1:] for p in params if p.startswith(node + "/")}
    documented = guide_names("Node parameters")
    test.assertEqual(sorted(private - documented), [], "node parameters missing from the guide")
    spaces = {n.split("/")[0] for n in guide_names("Bench parameters", column=2)}
    bench = {p[len(ns) + 1:].split("/")[0] for p in params
             if p.startswith(ns + "/") and not p.startswith(node + "/")}
    # (dynamic_reconfigure's, robot_state_publisher's own, the plug-ins' namespaces)
    bench -= {"robot_state_publisher", "example_pid", "external"}
    test.assertEqual(sorted(bench - spaces), [], "bench parameter namespaces missing from the guide")
