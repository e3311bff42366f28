#!/usr/bin/env bash
# The main job: set up, build the FMUs, run the contact-model comparison and a ride.
# Results (PNG plots, CSV, summary.md) go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/python build_fmu.py --out build/fmu
.venv/bin/seatmodel compare-contacts --fmu build/fmu/SeatedHuman.fmu --out out/compare-contacts
.venv/bin/seatmodel ride --fmu build/fmu/SeatedHuman.fmu --vehicle-fmu build/fmu/VehicleRide.fmu \
  --road-class C --speed 20 --out out/ride
echo "done: see out/compare-contacts/summary.md and out/ride/summary.md"
