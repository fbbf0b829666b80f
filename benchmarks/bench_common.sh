# bench_common.sh — shell helpers shared by the script benchmarks (sourced).
# median X...: the middle value.  ratio A B: A / B.  target RATIO NEED TEXT:
# prints whether RATIO reaches NEED ("met" or "NOT MET (Nx)").
# bench_args "$@": sets vdbvox ($1), data ($2), preset (quick with --quick,
# else full) and res ($3 when it is a number, else 128 quick / 512 full).
# bench_skip NAME WHY: says why the benchmark skipped, records it, exits 0.
# bench_record NAME: reads a JSON object (settings, peers, tables) on stdin,
# adds the machine, date and preset, and writes $VDBVOX_BENCH_RESULTS/NAME.json
# atomically when that variable is set (scripts/bench_report.py reads it).
bench_args() {
  vdbvox="$1"
  data="$2"
  preset=full; [[ " $* " == *" --quick "* ]] && preset=quick
  res="${3:-}"; [[ "$res" =~ ^[0-9]+$ ]] || res=$([ "$preset" = quick ] && echo 128 || echo 512)
}
median() { python3 -c "import sys; v=sorted(float(x) for x in sys.argv[1:]); print(v[len(v)//2])" "$@"; }
ratio() { python3 -c "print($1 / $2)"; }
target() { python3 -c "r=$1; print('target: $3:', 'met' if r >= $2 else 'NOT MET (%.2fx)' % r)"; }
bench_skip() {
  echo "$1: skipped: $2"
  python3 -c 'import json, sys; print(json.dumps({"preset": sys.argv[1], "skipped": [{"what": sys.argv[2], "why": sys.argv[3]}], "tables": []}))' \
    "${preset:-full}" "$1" "$2" | bench_record "$1"
  exit 0
}
bench_record() {
  [ -n "${VDBVOX_BENCH_RESULTS:-}" ] || { cat > /dev/null; return 0; }
  python3 -c '
import json, os, sys, time
name, folder = sys.argv[1], sys.argv[2]
record = json.load(sys.stdin)
cpu = "unknown"
for line in open("/proc/cpuinfo"):
    if line.startswith("model name"):
        cpu = line.split(":", 1)[1].strip()
        break
mem = 0
for line in open("/proc/meminfo"):
    if line.startswith("MemTotal:"):
        mem = int(line.split()[1]) * 1024
record = {"benchmark": name, "preset": record.pop("preset", "full"),
          "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
          "machine": {"cpu": cpu, "hardware_threads": os.cpu_count(), "memory_bytes": mem},
          "skipped": [], "settings": {}, **record}
path = os.path.join(folder, name + ".json")
tmp = path + ".tmp.%d" % os.getpid()
with open(tmp, "w") as f:
    json.dump(record, f, indent=1)
os.replace(tmp, path)
print("results:", path)
' "$1" "$VDBVOX_BENCH_RESULTS"
}
