# Table I recipe (NTU RGB+D 60 recognition, cross-subject; --protocol CV for cross-view):
#   train --config params/train_ntu_table1.yaml --data-dir NTU --protocol CS --out runs/ntu_cs
#   evaluate --dataset ntu --data-dir NTU --model runs/ntu_cs/best.pt
# Both bodies of every sample, frames without a body dropped, 30 fps, metres in the
# body frame; the choices of the Table III recipe (params/train_cmu_table3.yaml).
# Validation is the protocol's test half (NTU has no separate validation split).
data: ntu
seed: 0
tau: 10
horizon: 10
window_stride: 10
loss_lambda: 0.4
displacement_scale: 0
huber_delta: 0.01
teacher_forcing_start: 0.0
epochs: 30
lr_step_epochs: 10
storage: float16
