# Table III recipe (CMU Mocap of Li et al., exp-maps, 1000 ms horizon):
#   train --config params/train_cmu_table3.yaml --data-dir ../shared/data/cmu_li --out runs/cmu
#   train ... --resume --epochs 100          # continue a stopped or finished run
#   train ... --refit --epochs E --out runs/cmu_refit   # the final fit, E = the best epoch
# The paper's optimisation (Adam 1e-3, x0.1 every 10 epochs, batch 16) and
# architecture; what the paper leaves open or where it is changed is said
# beside each line and in docs/paper_tables.md.
data: cmu-li
seed: 0
torch_threads: 1          # training: torch CPU threads (not the node's deprecated parameter)
tau: 10                   # 400 ms observed (the paper's input length of Table II)
horizon: 25               # 1000 ms at 40 ms per frame
window_stride: 2          # dense windows: every 2nd frame of every training file
loss_lambda: 0.4          # eq. 18, the paper's value
displacement_scale: 0     # 0 = measured on the training data: decoder velocities O(1)
huber_delta: 0.01         # eq. 15's beta in normalised units: L1-like, as the paper's angle loss
teacher_forcing_start: 0.0   # the decoder feeds back its own predictions in training, as at
                             # test time (measured better than p0 = 1; docs/paper_tables.md)
epochs: 15                # 2 CPU cores: 15 of the paper's 100 (~1 h a run here; epochs 21-100
                          # run at lr <= 1e-5); the rest: the same command, --resume --epochs 100
lr_step_epochs: 10
storage: int8             # int8 matrices (per-row scales), float16 rest: 10.3 M parameters in under 16 MB
