# Table II recipe (Human3.6M, exp-maps, 400 ms horizon), the choices of the Table III
# recipe (params/train_cmu_table3.yaml, measured there) on Martinez et al.'s release:
#   train --config params/train_h36m_table2.yaml --data-dir H36M --out runs/h36m
#   evaluate --dataset h36m --data-dir H36M --model runs/h36m/best.pt zero-velocity
# Training subjects S1, S6, S7, S8, S9; S11 validates (epochs are chosen on it); S5 is
# the test subject and is never read by train.
data: h36m
seed: 0
tau: 10                   # 400 ms observed, the paper's input length of Table II
horizon: 10               # 400 ms at 40 ms per frame (25 fps after 2x downsampling)
window_stride: 5          # every 5th frame of every training sequence (~40 k windows)
loss_lambda: 0.4
displacement_scale: 0
huber_delta: 0.01
teacher_forcing_start: 0.0
epochs: 15                # 15 of the paper's 100, as Table III: the held-out S11 error is flat
                          # from epoch 11 (0.0487-0.0488 over 11-17, docs/runs/h36m_table2_heldout_s0)
lr_step_epochs: 10
storage: float16
