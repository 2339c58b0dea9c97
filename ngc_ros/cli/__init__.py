"""Command-line entry points: train, evaluate, replay, record, convert, bench, demo."""
