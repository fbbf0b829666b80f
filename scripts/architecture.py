#!/usr/bin/env python3
"""architecture.py — the target graph of vdbvox: checked, and drawn.

    scripts/architecture.py check BUILD_DIR   fail on a forbidden edge (ctest: architecture_graph)
    scripts/architecture.py draw [BUILD_DIR]  write docs/architecture.dot and .svg

The graph comes from CMake itself (`cmake --graphviz`, on a fresh configure of
this source tree in a temporary folder, with the build's CUDA setting), so it
is the link graph the build really has, imported third-party targets
included.  `check` also reads BUILD_DIR/build.ninja: the link line of the GPU
test binary and the compile line of the CUDA renderer, which is where a
dependency leaking through a static library's interface would show.

The rules are the ones docs/ARCHITECTURE.md states:
  - every target of ours depends only on the targets its row in ALLOWED names
    (one arrow direction: tools -> backends/cuda -> core concerns, and inside
    core from render down to base); a new target or edge must be added there,
    on purpose;
  - each third-party library enters only the targets that need it (THIRD_PARTY);
  - the CUDA renderer and the GPU tests reach, transitively, nothing of ours
    beyond render, views, image and base, and none of OpenVDB, Embree, CGAL,
    GMP/MPFR or OpenImageIO;
  - nothing but the programs (the vdbvox executable, the Python module, tests,
    benchmarks) and tools/ itself links a target of tools/.
Standard library only; run with any Python 3.
"""
import os
import re
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Our library targets and the only targets of ours each may link directly.
ALLOWED = {
    "vdbvox_base": set(),
    "vdbvox_nanovdb_headers": set(),
    "vdbvox_views": {"vdbvox_base", "vdbvox_nanovdb_headers"},
    "vdbvox_volume": {"vdbvox_views", "vdbvox_base"},
    "vdbvox_formats": {"vdbvox_volume", "vdbvox_base"},
    "vdbvox_image": {"vdbvox_base"},
    "vdbvox_image_oiio": set(),
    "vdbvox_mesh_solid": {"vdbvox_volume", "vdbvox_base"},
    "vdbvox_mesh": {"vdbvox_volume", "vdbvox_base", "vdbvox_mesh_solid", "vdbvox_image"},
    "vdbvox_procedural": {"vdbvox_volume", "vdbvox_base"},
    "vdbvox_render_accel": {"vdbvox_views", "vdbvox_base"},
    "vdbvox_render": {"vdbvox_views", "vdbvox_image", "vdbvox_base", "vdbvox_render_accel"},
    "vdbvox_render_embree": {"vdbvox_render", "vdbvox_mesh", "vdbvox_base"},
    "vdbvox_octree": {"vdbvox_volume", "vdbvox_views", "vdbvox_base"},
    # The DAG is built from the octree's cells (and back), so it links the octree.
    "vdbvox_dag": {"vdbvox_octree", "vdbvox_volume", "vdbvox_views", "vdbvox_base"},
    "vdbvox_vdb": {"vdbvox_volume", "vdbvox_mesh", "vdbvox_base"},
    "vdbvox_nanovdb": {"vdbvox_views", "vdbvox_base", "vdbvox_volume"},
    "vdbvox_cuda": {"vdbvox_render", "vdbvox_views", "vdbvox_base"},
    "vdbvox_backends": {"vdbvox_volume", "vdbvox_formats", "vdbvox_octree", "vdbvox_dag", "vdbvox_vdb"},
    # `vdbvox view`'s server and handlers: the executable and its tests only.
    "vdbvox_viewer": {"vdbvox_frontend", "vdbvox_volume", "vdbvox_render", "vdbvox_render_embree", "vdbvox_image",
                      "vdbvox_turbojpeg"},
    "vdbvox_turbojpeg": set(),
    # What the front ends (the executable, the Python module) share.
    "vdbvox_frontend": {"vdbvox_backends", "vdbvox_volume", "vdbvox_mesh", "vdbvox_procedural", "vdbvox_render",
                        "vdbvox_render_embree", "vdbvox_octree", "vdbvox_dag", "vdbvox_vdb", "vdbvox_cuda"},
}
# Flags only (warnings): every target may link it.
FLAG_TARGETS = {"vdbvox_warnings"}
# Programs: the executable, tests, benchmarks, fuzz targets.  They may link anything of ours.
PROGRAM = re.compile(r"^(vdbvox|vdbvox_python|vdbvox_\w+_tests|bench_\w+|fuzz_\w+)$")

# Third-party libraries that only some targets may link (programs aside).
THIRD_PARTY = {
    "OpenVDB::openvdb": {"vdbvox_vdb"},
    "embree": {"vdbvox_render_embree"},
    "CGAL": {"vdbvox_mesh_solid"},  # CGAL::CGAL is an alias; the graph names the target CGAL
    "PkgConfig::OIIO": {"vdbvox_image_oiio"},
    "nlohmann_json::nlohmann_json": {"vdbvox_procedural", "vdbvox_frontend", "vdbvox_viewer"},
    "PkgConfig::VDBVOX_HTTPLIB": {"vdbvox_viewer"},
    "CLI11::CLI11": {"vdbvox_frontend"},
    "CUDA::cudart_static": {"vdbvox_cuda"},
}
# What the GPU binaries may reach, transitively, of ours; and what they must not reach at all.
GPU_ROOTS = ("vdbvox_cuda", "vdbvox_gpu_tests")
GPU_OURS = {"vdbvox_cuda", "vdbvox_render", "vdbvox_render_accel", "vdbvox_views", "vdbvox_image",
            "vdbvox_base", "vdbvox_nanovdb_headers", "vdbvox_warnings"}
GPU_FORBIDDEN_LIBS = ("libopenvdb", "libembree", "libgmp", "libmpfr", "libOpenImageIO", "libImath",
                      "libboost", "libvdbvox_vdb", "libvdbvox_octree", "libvdbvox_dag", "libvdbvox_mesh",
                      "libvdbvox_volume")
TOOLS_TARGETS = {"vdbvox_backends", "vdbvox_frontend", "vdbvox_viewer", "vdbvox_turbojpeg", "vdbvox"}


def cache_value(build_dir, name):
    path = os.path.join(build_dir, "CMakeCache.txt")
    if not os.path.exists(path):
        return None
    for line in open(path, encoding="utf-8", errors="replace"):
        if line.startswith(name + ":"):
            return line.split("=", 1)[1].strip()
    return None


def read_graph(build_dir):
    """{target: set(direct link dependencies)} from a fresh configure with the build's CUDA setting."""
    args = []
    cuda = cache_value(build_dir, "VDBVOX_WITH_CUDA") if build_dir else None
    if cuda is not None:
        args.append("-DVDBVOX_WITH_CUDA=" + cuda)
        compiler = cache_value(build_dir, "CMAKE_CUDA_COMPILER")
        if cuda.upper() in ("ON", "TRUE", "1") and compiler:
            args.append("-DCMAKE_CUDA_COMPILER=" + compiler)
    # The Python module too, when the build has it (it needs the same interpreter, with nanobind).
    python_on = cache_value(build_dir, "VDBVOX_WITH_PYTHON") if build_dir else None
    interpreter = cache_value(build_dir, "Python_EXECUTABLE") if build_dir else None
    if python_on and python_on.upper() in ("ON", "TRUE", "1") and interpreter:
        args += ["-DVDBVOX_WITH_PYTHON=ON", "-DPython_EXECUTABLE=" + interpreter]
    with tempfile.TemporaryDirectory(prefix="vdbvox-graph-") as tmp:
        dot = os.path.join(tmp, "graph.dot")
        cmake = os.environ.get("VDBVOX_CMAKE", "cmake")
        run = subprocess.run([cmake, "-S", REPO, "-B", os.path.join(tmp, "build"), "--graphviz=" + dot] + args,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if run.returncode != 0 or not os.path.exists(dot):
            sys.exit("architecture: cmake could not configure the tree for its graph:\n" + run.stdout[-3000:])
        text = open(dot, encoding="utf-8").read()
        order_only = set()
        edges_file = os.path.join(tmp, "build", "vdbvox-order-only-edges.txt")
        if os.path.exists(edges_file):
            for line in open(edges_file, encoding="utf-8"):
                if line.split():
                    order_only.add(tuple(line.split()))
    graph = {}
    for m in re.finditer(r'^\s*"node\d+" \[ label = "([^"\\]+)', text, re.M):
        graph.setdefault(m.group(1), set())  # an alias reads "NAME\n(ALIAS)": NAME is what edges use
    for m in re.finditer(r"->.*// (\S+) -> (\S+)\s*$", text, re.M):
        if (m.group(1), m.group(2)) in order_only:
            continue  # built first, not linked (vdbvox_build_before)
        graph.setdefault(m.group(1), set()).add(m.group(2))
    if "vdbvox_base" not in graph:
        sys.exit("architecture: the graph has no vdbvox_base target; is this the vdbvox tree?")
    return graph


def closure(graph, root):
    seen, todo = set(), [root]
    while todo:
        t = todo.pop()
        for d in graph.get(t, ()):
            if d not in seen:
                seen.add(d)
                todo.append(d)
    return seen


def ninja_block(build_ninja, header_pattern):
    """The variable lines of the first build statement whose header matches."""
    lines = build_ninja.split("\n")
    for i, line in enumerate(lines):
        if re.match(header_pattern, line):
            block = []
            for l in lines[i + 1:]:
                if not l.startswith("  "):
                    break
                block.append(l.strip())
            return block
    return None


def check(build_dir):
    graph = read_graph(build_dir)
    problems = []
    ours = {t for t in graph if t.startswith("vdbvox")}
    for t in sorted(ours):
        deps = {d for d in graph[t] if d.startswith("vdbvox")} - FLAG_TARGETS
        if PROGRAM.match(t) and t not in ALLOWED:
            continue
        if t in FLAG_TARGETS:
            continue
        if t not in ALLOWED:
            problems.append(f"{t}: a new library target; give it a row in ALLOWED (scripts/architecture.py) "
                            "and a place in docs/ARCHITECTURE.md")
            continue
        for d in sorted(deps - ALLOWED[t]):
            problems.append(f"{t} -> {d}: not an allowed dependency (allowed: {', '.join(sorted(ALLOWED[t])) or 'none'})")
    for t in sorted(graph):
        for d in sorted(graph[t]):
            if d in THIRD_PARTY and not PROGRAM.match(t) and t not in THIRD_PARTY[d]:
                problems.append(f"{t} -> {d}: {d} may enter only {', '.join(sorted(THIRD_PARTY[d])) or 'the programs'}")
            if d in TOOLS_TARGETS and not PROGRAM.match(t) and t not in TOOLS_TARGETS:
                problems.append(f"{t} -> {d}: only programs may link a target of tools/")
            if d == "vdbvox":
                problems.append(f"{t} -> vdbvox: nothing links the executable")
    for root in GPU_ROOTS:
        if root not in graph:
            continue
        reach = closure(graph, root)
        for d in sorted(reach):
            if d.startswith("vdbvox") and d not in GPU_OURS and not PROGRAM.match(d):
                problems.append(f"{root} reaches {d}: the GPU binaries may use only {', '.join(sorted(GPU_OURS))}")
            if d in ("OpenVDB::openvdb", "OpenVDB::nanovdb", "embree", "CGAL", "PkgConfig::OIIO"):
                problems.append(f"{root} reaches {d}")
    checked_ninja = False
    ninja_path = os.path.join(build_dir, "build.ninja")
    if os.path.exists(ninja_path) and "vdbvox_cuda" in graph:
        ninja = open(ninja_path, encoding="utf-8", errors="replace").read()
        link = ninja_block(ninja, r"^build tests/vdbvox_gpu_tests[ :].*CXX_EXECUTABLE_LINKER")
        if link is None:
            problems.append("build.ninja has no link statement for tests/vdbvox_gpu_tests")
        else:
            libs = " ".join(l for l in link if l.startswith("LINK_LIBRARIES"))
            for bad in GPU_FORBIDDEN_LIBS:
                if bad in libs:
                    problems.append(f"tests/vdbvox_gpu_tests links {bad}* ({ninja_path})")
        compile_ = ninja_block(ninja, r"^build \S*cuda_renderer\.cu\.o: ")
        if compile_ is None:
            problems.append("build.ninja has no compile statement for cuda_renderer.cu")
        else:
            flags = " ".join(l for l in compile_ if l.startswith(("DEFINES", "INCLUDES", "FLAGS")))
            for bad in ("OPENVDB", "Imath", "embree", "OpenImageIO", "CGAL"):
                if bad in flags:
                    problems.append(f"cuda_renderer.cu compiles with {bad} in its flags")
        checked_ninja = True
    # The picture shows the full build, CUDA included: a build without CUDA
    # (the sanitizer stage) has a smaller graph and says nothing about it.
    picture_checked = "vdbvox_cuda" in graph
    if picture_checked and draw_dot(graph) != read_committed_dot():
        problems.append("docs/architecture.dot (and .svg) no longer show the graph: run scripts/architecture.py draw")
    if problems:
        print("architecture: %d problem(s) in the target graph:" % len(problems))
        for p in problems:
            print("  " + p)
        return 1
    print(f"architecture: {len(ours)} targets of ours, {sum(len(v) for v in graph.values())} edges; "
          f"every edge allowed, GPU binaries free of backends and heavy libraries"
          + ("" if checked_ninja else " (no build.ninja with CUDA: link lines not read)")
          + ("; docs/architecture.dot is current" if picture_checked
             else "; docs/architecture.dot not compared (it shows the build with CUDA)"))
    return 0


# ------------------------------------------------------------------ drawing

GROUPS = [
    ("core/", ["vdbvox_base", "vdbvox_views", "vdbvox_nanovdb_headers", "vdbvox_volume", "vdbvox_formats",
               "vdbvox_image", "vdbvox_image_oiio", "vdbvox_mesh", "vdbvox_mesh_solid", "vdbvox_procedural",
               "vdbvox_render_accel", "vdbvox_render", "vdbvox_render_embree"]),
    ("backends", ["vdbvox_octree", "vdbvox_dag", "vdbvox_vdb", "vdbvox_nanovdb"]),
    ("cuda/", ["vdbvox_cuda"]),
    ("tools/", ["vdbvox_backends", "vdbvox_frontend", "vdbvox_viewer", "vdbvox_turbojpeg", "vdbvox"]),
    ("python/", ["vdbvox_python"]),
]
THIRD_PARTY_LABELS = {
    "glm::glm": "GLM", "TBB::tbb": "TBB", "Threads::Threads": "Threads", "OpenVDB::openvdb": "OpenVDB",
    "embree": "Embree 3", "CGAL": "CGAL", "PkgConfig::OIIO": "OpenImageIO",
    "nlohmann_json::nlohmann_json": "nlohmann-json", "CLI11::CLI11": "CLI11", "CUDA::cudart_static": "CUDA runtime",
    "PkgConfig::VDBVOX_HTTPLIB": "cpp-httplib",
}


# Drawn dashed: the image concern loads its OpenImageIO plugin at run time (dlopen), it does not link it.
LOADS = [("vdbvox_image", "vdbvox_image_oiio")]


def transitive_reduction(graph, nodes):
    """Edges among `nodes` that no longer path implies: the picture's arrows."""
    kept = {}
    for t in nodes:
        direct = {d for d in graph[t] if d in nodes}
        implied = set()
        for d in direct:
            implied |= closure(graph, d) & nodes
        kept[t] = direct - implied
    return kept


def draw_dot(graph):
    """A deterministic, readable dot source: our library targets by folder, third-party leaves; of our
    own edges only those no other path implies (the graph's transitive reduction)."""
    shown = [t for _, ts in GROUPS for t in ts if t in graph]
    reduced = transitive_reduction(graph, set(shown))
    out = ["// Generated by scripts/architecture.py draw from the CMake target graph; do not edit.",
           'digraph vdbvox {', '  rankdir=BT; newrank=true; nodesep=0.25; ranksep=0.45;',
           '  node [shape=box, style="rounded,filled", fillcolor="#eef3fb", fontname="Helvetica", fontsize=11];',
           '  edge [color="#5b6b80", arrowsize=0.6];']
    for name, targets in GROUPS:
        present = [t for t in targets if t in graph]
        if not present:
            continue
        out.append(f'  subgraph "cluster_{name}" {{ label="{name}"; fontname="Helvetica"; color="#9aa7b8";')
        for t in present:
            label = {"vdbvox": "vdbvox (executable)", "vdbvox_python": "vdbvox._vdbvox (Python module)"}.get(
                t, t.replace("vdbvox_", ""))
            out.append(f'    "{t}" [label="{label}"];')
        out.append("  }")
    thirds = sorted({d for t in shown for d in graph[t] if d in THIRD_PARTY_LABELS})
    for d in thirds:
        out.append(f'  "{d}" [label="{THIRD_PARTY_LABELS[d]}", fillcolor="#fdf1dc"];')
    for t in shown:
        for d in sorted(reduced[t]):
            out.append(f'  "{t}" -> "{d}";')
        for d in sorted(graph[t]):
            if d in THIRD_PARTY_LABELS:
                out.append(f'  "{t}" -> "{d}" [color="#c08a2c"];')
    for t, d in LOADS:
        if t in graph and d in graph:
            out.append(f'  "{t}" -> "{d}" [style=dashed, label=" loads", fontsize=9, fontname="Helvetica"];')
    out.append("}")
    return "\n".join(out) + "\n"


def read_committed_dot():
    path = os.path.join(REPO, "docs", "architecture.dot")
    return open(path, encoding="utf-8").read() if os.path.exists(path) else ""


def draw(build_dir):
    graph = read_graph(build_dir)
    if "vdbvox_cuda" not in graph:
        sys.exit("architecture: the picture shows the full build, CUDA included, and this configuration has no "
                 "CUDA compiler (nvcc); draw it where nvcc is installed")
    dot = draw_dot(graph)
    dot_path = os.path.join(REPO, "docs", "architecture.dot")
    svg_path = os.path.join(REPO, "docs", "architecture.svg")
    with open(dot_path, "w", encoding="utf-8") as f:
        f.write(dot)
    run = subprocess.run(["dot", "-Tsvg", dot_path], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if run.returncode != 0:
        sys.exit("architecture: graphviz 'dot' failed (apt-get install graphviz): " + run.stderr)
    tmp = svg_path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(run.stdout)
    os.replace(tmp, svg_path)
    print(f"architecture: wrote {os.path.relpath(dot_path, REPO)} and {os.path.relpath(svg_path, REPO)}")
    return 0


def main(argv):
    if len(argv) >= 2 and argv[1] == "check" and len(argv) == 3:
        return check(argv[2])
    if len(argv) >= 2 and argv[1] == "draw" and len(argv) <= 3:
        return draw(argv[2] if len(argv) == 3 else None)
    print(__doc__.split("\n\n")[1], file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
