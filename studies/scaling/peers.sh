#!/usr/bin/env bash
# softdem against LAMMPS (pair gran/hooke/history) and LIGGGHTS (gran model hooke/stiffness,
# tangential history) on the same initial configuration: particle-steps per second, one core.
# The peers use a linear spring with a dashpot tuned to the same restitution (they have no
# Walton-Braun model in their Debian builds); softdem runs the exact Walton-Braun model.
# Needs: apt-get install lammps liggghts. Usage: studies/scaling/peers.sh [BUILD_DIR] > table.md
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$here/build}"
work="$(mktemp -d)"
scene="$here/studies/scenes/default.toml"
py=/usr/bin/python3

# Hooke spring with the Walton-Braun loading stiffness K1 and a dashpot for e = 0.85:
# zeta = -ln e / sqrt(pi^2 + ln^2 e), gamma_n = 2 zeta sqrt(K1 / m_eff).
k1=$("$build/edmd/edmd" check "$scene" | sed -n 's/^Walton-Braun K1 = \([0-9.e+-]*\) N\/m.*/\1/p')
gamma=$($py -c "import math; e=0.85; z=-math.log(e)/math.sqrt(math.pi**2+math.log(e)**2); print(2*z*math.sqrt($k1/(1.308e-6/2)))")

# Particle-steps per second of a LAMMPS-style run, from the "Loop time" line of its log.
peer_rate() { # BINARY INPUT LOG
  (cd "$work" && "$1" -in "$2" -log "$3" -screen none >/dev/null 2>&1
   sed -n 's/^Loop time of \([0-9.e+-]*\) on 1 procs for \([0-9]*\) steps with \([0-9]*\) atoms.*/\1 \2 \3/p' "$3") |
    awk '{print $2 * $3 / $1}'
}
# True if rate A is higher than B (B may be NA).
faster() { [ -n "$1" ] && { [ "$2" = NA ] || $py -c "import sys; sys.exit(0 if $1 > $2 else 1)"; }; }

echo "| N | phi | mu | steps | softdem | LAMMPS (best skin, d) | LIGGGHTS (best skin, d) | softdem/LAMMPS | softdem/LIGGGHTS |"
echo "|---|---|---|---|---|---|---|---|---|"
# CASES="N PHI MU;N PHI MU;..." overrides the list.
IFS=';' read -ra cases <<< "${CASES:-1000 0.05 0.1;1000 0.1 0.1;1000 0.2 0.1;1000 0.4 0.1;1000 0.1 0;32000 0.2 0.1;256000 0.2 0.1}"
for case in "${cases[@]}"; do
  set -- $case
  n=$1; phi=$2; mu=$3
  steps=$($py -c "print(max(200, int(4e7 / $n)))")
  sets=(--set particles.count=$n --set box.solid_fraction=$phi --set contact.friction=$mu --set initial.melt_sweeps=20
        --set output.energy_samples=2 --set output.snapshots=2 --set observers.velocity_distribution=false
        --set observers.pair_correlation=false --set observers.structure=false --set observers.pressure=false)
  "$build/edmd/edmd" run "$scene" "${sets[@]}" --set run.duration=1e-12 --output "$work/init.h5" --quiet
  $py "$here/studies/scaling/export_lammps.py" "$work/init.h5" "$work/init.data" >/dev/null
  duration=$($py -c "print($steps * 4e-7)")
  "$build/softdem/softdem" run "$scene" "${sets[@]}" --set run.duration=$duration --output "$work/dem.h5" \
      --summary "$work/dem.json" --quiet
  ours=$($py -c "import json; s=json.load(open('$work/dem.json')); print(s['steps'] * $n / s['wall_seconds'])")
  # The peers' Verlet skins (m) are fixed for a run: each is run with every skin in PEER_SKINS
  # (0.2, 0.05 and 0.02 diameters by default) and its best rate is reported, with that skin.
  lmp_rate=NA; lmp_skin=NA; lig_rate=NA; lig_skin=NA
  for skin in ${PEER_SKINS:-0.0002 0.00005 0.00002}; do
  cat > "$work/in.lammps" <<IN
units si
atom_style sphere
boundary p p p
newton off
comm_modify vel yes
read_data $work/init.data
pair_style gran/hooke/history $k1 NULL $gamma 0.0 $mu 0
pair_coeff * *
neighbor $skin bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/sphere
timestep 4e-7
thermo $steps
run $steps
IN
  rate=$(peer_rate lmp in.lammps log.lmp)
  if faster "$rate" "$lmp_rate"; then lmp_rate=$rate; lmp_skin=$skin; fi
  if command -v liggghts >/dev/null; then
    cat > "$work/in.liggghts" <<IN
atom_style granular
atom_modify map array
boundary p p p
newton off
communicate single vel yes
units si
read_data $work/init.data
neighbor $skin bin
neigh_modify delay 0
fix m1 all property/global kn peratomtypepair 1 $k1
fix m2 all property/global kt peratomtypepair 1 $($py -c "print(2/7*$k1)")
fix m3 all property/global gamman peratomtypepair 1 $gamma
fix m4 all property/global gammat peratomtypepair 1 0
fix m5 all property/global coefficientFriction peratomtypepair 1 $mu
pair_style gran model hooke/stiffness tangential history
pair_coeff * *
fix integr all nve/sphere
timestep 4e-7
thermo $steps
run $steps
IN
    rate=$(peer_rate liggghts in.liggghts log.lig)
    if faster "$rate" "$lig_rate"; then lig_rate=$rate; lig_skin=$skin; fi
  fi
  done
  $py - "$n" "$phi" "$mu" "$steps" "$ours" "$lmp_rate" "$lig_rate" "$lmp_skin" "$lig_skin" <<'PY'
import sys
n, phi, mu, steps, ours, lmp, lig, lmp_skin, lig_skin = sys.argv[1:]
f = lambda x: f"{float(x):.3g}" if x not in ("", "NA") else "n/a"
r = lambda a, b: f"{float(a) / float(b):.2f}" if b not in ("", "NA") else "n/a"
d = lambda s: f"{float(s) / 1e-3:g}" if s != "NA" else "n/a"  # skin in diameters (d = 1 mm)
print(f"| {n} | {phi} | {mu} | {steps} | {f(ours)} | {f(lmp)} ({d(lmp_skin)}) | {f(lig)} ({d(lig_skin)}) "
      f"| {r(ours, lmp)} | {r(ours, lig)} |")
PY
done
rm -rf "$work"
