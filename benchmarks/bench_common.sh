# bench_common.sh — shell helpers shared by the script benchmarks (sourced).
# median X...: the middle value.  ratio A B: A / B.  target RATIO NEED TEXT:
# prints whether RATIO reaches NEED ("met" or "NOT MET (Nx)").
median() { python3 -c "import sys; v=sorted(float(x) for x in sys.argv[1:]); print(v[len(v)//2])" "$@"; }
ratio() { python3 -c "print($1 / $2)"; }
target() { python3 -c "r=$1; print('target: $3:', 'met' if r >= $2 else 'NOT MET (%.2fx)' % r)"; }
