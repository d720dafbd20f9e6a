#!/usr/bin/env bash
# Rebuild the three datasets and retrain every bundled risk checkpoint from scratch, with
# the options the bundled ones were trained with (docs/models.md). CPU, one thread per
# process (the `ggtp train` default); JOBS trainings at a time (default 2).
# Seed 0 goes to <model>/ (what RiskMonitor loads), seeds 1 and 2 to <model>/seed-<k>/
# (what `ggtp eval risk` averages over). Every choice here was made on validation only.
# Usage: [PROTOCOLS="paper context"] scripts/train_checkpoints.sh [GGTP_COMMAND]
# PROTOCOLS=context retrains only the context checkpoints (what a context-label change
# needs; the paper labels do not read reach, containment or state).
set -euo pipefail
GGTP=${1:-ggtp}
JOBS=${JOBS:-2}
PROTOCOLS=${PROTOCOLS:-paper context}
CK=src/ggtp/data/checkpoints

case " $PROTOCOLS " in *" paper "*)
  $GGTP data build --protocol paper --out datasets/paper/scene ;;
esac
case " $PROTOCOLS " in *" context "*)
  $GGTP data build --protocol context --out datasets/context/scene
  $GGTP data build --protocol context --split unseen-types --out datasets/context/unseen-types ;;
esac

out() {  # out PROTOCOL SPLIT MODEL SEED
  if [ "$4" = 0 ]; then echo "$CK/$1/$2/$3"; else echo "$CK/$1/$2/$3/seed-$4"; fi
}
# The edge columns every model read before `gap_h` existed (issue 12 round 3): the paper
# checkpoints and the unseen-types pairwise MLP were chosen with them, so they keep them.
OLD_EDGES='["distance","distance_h","dy","kb_level","kb_level_otherwise","risk_physical","risk_thermal","risk_fall","risk_chemical","risk_electrical","risk_water","kb_conditional","kb_when_active","kb_when_hot","kb_when_wet","kb_when_inside","rel_inside","rel_on","rel_controls","entity_pair"]'
# paper Graphormer: 32 Gaussians over 0-2.5 m, chosen on validation among 16/32 x 2.5/6 m
PAPER_G="--epochs 30 --patience 8 -o n_gaussians=32 -o gauss_max_m=2.5 -o 'edge_features=$OLD_EDGES' --min-recall 0.99"
PAPER_M="--epochs 30 --patience 8 -o n_gaussians=32 -o 'edge_features=$OLD_EDGES' --min-recall 0.99"
# context/scene: every column (gap_h included) and its Gaussian expansion; 30 epochs,
# patience 6 (beat 12 epochs, patience 4, on validation for both models, round 3b)
CONTEXT="--epochs 30 --patience 6 -o 'edge_rbf_features=[\"distance\",\"distance_h\",\"gap_h\"]'"
# unseen-types: 20 epochs, patience 5 (beat 6 epochs, patience 3, on validation, round 3b);
# the Graphormer reads every column with gap_h and its Gaussians, as context/scene (won on
# validation, round 4); the pairwise MLP keeps the 20 earlier columns (gap_h lost there)
UNSEEN_G="--epochs 20 --patience 5 -o 'edge_rbf_features=[\"distance\",\"distance_h\",\"gap_h\"]'"
UNSEEN_M="--epochs 20 --patience 5 -o 'edge_features=$OLD_EDGES'"
{
  for seed in 0 1 2; do
    for model in graphormer pairwise_mlp; do
      echo "--protocol context --split scene --model $model --seed $seed $CONTEXT --out $(out context scene $model $seed)"
    done
    echo "--protocol paper --split scene --model graphormer --seed $seed $PAPER_G --out $(out paper scene graphormer $seed)"
    echo "--protocol paper --split scene --model pairwise_mlp --seed $seed $PAPER_M --out $(out paper scene pairwise_mlp $seed)"
    echo "--protocol context --split unseen-types --model graphormer --seed $seed $UNSEEN_G --out $(out context unseen-types graphormer $seed)"
    echo "--protocol context --split unseen-types --model pairwise_mlp --seed $seed $UNSEEN_M --out $(out context unseen-types pairwise_mlp $seed)"
  done
  for seed in 0 1 2; do
    echo "--protocol paper --split scene --model ggtp_transformerconv --seed $seed --epochs 15 --patience 5 --min-recall 0.99 --out $(out paper scene ggtp_transformerconv $seed)"
    for split in scene unseen-types; do
      echo "--protocol context --split $split --model ggtp_transformerconv --seed $seed --epochs 3 --patience 2 --out $(out context $split ggtp_transformerconv $seed)"
    done
  done
} | grep -E -- "--protocol ($(echo $PROTOCOLS | tr ' ' '|')) " \
  | xargs -P "$JOBS" -L 1 $GGTP train --json
