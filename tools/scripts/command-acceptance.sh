#!/usr/bin/env bash
# Issue 21's acceptance for a policy (or the bare CPG: none): each command held over 20 seeds that
# training never used (5000..5019), flat ground, earth gravity, through the wire, and the same
# commands Froude-scaled on mars and moon. Prints one row a case, the figures the issue judges.
#
# Usage: tools/scripts/command-acceptance.sh BOOGIE_EXE POLICY [EPISODES]
#   POLICY: an exported policy.bqn (as the firmware runs it) or a trained policy.bin
set -euo pipefail
boogie=${1:?usage: command-acceptance.sh BOOGIE_EXE POLICY [EPISODES]}
policy=${2:?usage: command-acceptance.sh BOOGIE_EXE POLICY [EPISODES]}
episodes=${3:-20}
py=/usr/bin/python3

row() {  # LABEL GRAVITY VX WZ DURATION
  local json
  json=$("$boogie" eval --policy "$policy" --episodes "$episodes" --seed 5000 --gravity "$2" --command="$3,$4" --duration "$5" --json)
  "$py" - "$1" "$json" <<'PY'
import json, sys
label, j = sys.argv[1], json.loads(sys.argv[2])
t = j["command_tracking"]
c = j["criteria"]
def f(v, fmt="{:.4f}"):
    return "-" if v is None else fmt.format(v)
print(f"{label:<22} falls {j['falls']:>2}  vx {f(t.get('vx_mean_mps'))} rms {f(t.get('vx_rms_error_mps'))} worst {f(t.get('worst_vx_rms_error_mps'))}"
      f"  wz {f(t.get('wz_mean_radps'))} rms {f(t.get('wz_rms_error_radps'))} worst {f(t.get('worst_wz_rms_error_radps'))}"
      f"  strayed {f(t.get('max_distance_from_start_m'), '{:.3f}')} m  score {j['reward_mean']:.2f}"
      f"  3+feet {j['min_stance_3plus_fraction']:.3f}  drift {j['worst_lateral_drift_ratio']:.3f}  duty {j['worst_duty_factor_error']:.3f}"
      f"  criteria {'all' if all(c.values()) else ','.join(k for k, v in c.items() if not v)}")
PY
}

for g in earth mars moon; do
  s=$("$py" -c "import math; print(math.sqrt({'earth': 9.80665, 'mars': 3.72076, 'moon': 1.62}['$g'] / 9.80665))")
  sc() { "$py" -c "import math; print(math.trunc($1 * $s * 1e4) / 1e4)"; }  # truncated: within the scaled bounds
  row "$g vx 0.1" $g "$(sc 0.1)" 0 10
  row "$g vx 0.2" $g "$(sc 0.2)" 0 10
  row "$g vx 0.3" $g "$(sc 0.3)" 0 10
  row "$g vx -0.1" $g "$(sc -0.1)" 0 10
  for wz in 0.3 -0.3 0.6 -0.6; do row "$g arc 0.15,$wz" $g "$(sc 0.15)" "$(sc $wz)" 10; done
  for wz in 0.5 -0.5; do row "$g spot $wz" $g 0 "$(sc $wz)" 14; done
done
