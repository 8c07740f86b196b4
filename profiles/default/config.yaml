# Local run (Snakemake picks profiles/default up by itself): both cores of this machine.
cores: 2
rerun-incomplete: true
printshellcmds: true
