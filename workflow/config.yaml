# Defaults of workflow/Snakefile; override with --config KEY=VALUE.
runner: target/release/runner
data: ""
methods: all
shards: 3
threads: 2
mem_mb: 4000
runtime_minutes: 120
out: results-workflow
args: ""
