#!/bin/bash
# STUDY (issue 17's candidates; Documentation/PartialFolds.md, "The issue's other candidates,
# measured"): every candidate on the study sheet, the polyp on the fold's side (55) and crest (60).
# Usage: run_study.sh PLUGIN   (a build of this commit)
P=$1
cd "$(dirname "$0")"
run() { # label "ENV=..." mechanism x [properties]
  env $2 pvbatch study_candidates.py $P "$1" "$3" "${@:4}" 2>&1 | grep RESULT
}
EP="End Pull (paper)"
for x in 55 60; do
  run endpull X=0 "$EP" $x
  run growth X=0 "Fold Growth + End Pull" $x
  for jm in 0.5 0.1 0.03 0.015; do run gent$jm FR_GENT_JM=$jm "$EP" $x; done
  for c in 1 3; do run circ$c FR_CIRC=$c "$EP" $x; done
  for k in 1e-5 3e-5 1e-4 1e-3 1e-2; do run found$k FR_FOUNDATION=$k "$EP" $x; done
done
run endpull-full X=0 "$EP" 55 AutomaticStop=0
for c in 1 3; do run circ$c-full FR_CIRC=$c "$EP" 55 AutomaticStop=0; done
