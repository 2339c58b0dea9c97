"""Training the NGC network: datasets of windows, the epoch loop, logs and resume."""
