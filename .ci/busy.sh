#!/usr/bin/env bash
# Run a command on a machine made busier on purpose: K busy processes pinned to every CPU, stopped
# when the command ends (whatever way it ends). Prints the loop-speed figure (10 M Python
# additions) under that load first, so that runs can be compared across machines.
#   .ci/busy.sh K COMMAND [ARGS...]
set -u
k=${1:?usage: busy.sh K COMMAND [ARGS...]}; shift
pids=()
stop() { [ ${#pids[@]} -gt 0 ] && kill "${pids[@]}" 2>/dev/null; wait "${pids[@]}" 2>/dev/null; pids=(); }
trap stop EXIT INT TERM
for cpu in $(seq 0 $(( $(nproc) - 1 ))); do
  for _ in $(seq "$k"); do
    if command -v taskset >/dev/null; then taskset -c "$cpu" python3 -c "while True: pass" &
    else python3 -c "while True: pass" &
    fi
    pids+=($!)
  done
done
python3 -c "import time; t=time.perf_counter(); s=0
for i in range(10_000_000): s+=i
print(f'busy.sh: $k busy process(es) per CPU; 10 M additions take {time.perf_counter()-t:.2f} s here')"
"$@"
rc=$?
stop
exit $rc
