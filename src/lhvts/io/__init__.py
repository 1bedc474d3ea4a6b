"""Input and output: mission files (TOML -> validated ``lhvts.spec.Mission``) and result files
(history, summary, events), written atomically. Nothing here integrates a flight."""
