# Recipe of the embedded default model (ngc_ros/resources/default_model.pt):
#   train --config params/train_default.yaml --data-dir ../shared/data/cmu
# Real CMU clips (last 25% of each held out) + synthetic labelled motion,
# NTU/Kinect-v2 25-joint layout, metres, body frame, 25 fps, tau 10 (400 ms),
# horizon 10 (400 ms). Architecture and loss weights are the paper's; the
# schedule is shortened to fit 2 CPU cores in under 20 minutes.
data: cmu-clips
out: runs/default
export: ngc_ros/resources/default_model.pt
half: true              # float16 weights: the file stays under 16 MB
seed: 0
synthetic: 8            # synthetic sequences topping up the few real labels
torch_threads: 1        # 1 thread is faster than 2 for batch-16 LSTMs here
tau: 10
horizon: 10
loss_lambda: 0.4        # eq. 18, the paper's value
unit_penalty: false     # eq. 15's (x^2+y^2+z^2-1)^2 is for unit-scale angles, not metres
huber_delta: 0.05       # in normalised units (~1.5 cm): L1-like on typical errors
displacement_scale: 0   # 0 = measure the RMS frame displacement on the training data
epochs: 12
lr_step_epochs: 5       # x0.1 every 5 epochs (paper: every 10 of 100)
teacher_forcing_decay: 0.6   # paper: 0.995 per epoch over 100 epochs; 12 epochs need faster
