# The paper's order (Section 3.3): vision trains the shared LSTM, then hearing and touch learn
# on it frozen, each in its own extend stage (the pipeline's steps: `pipeline` in config.yaml).
name: sequential
