"""What every Part uses: run profiles, the job runner and its cache, the figure registry, the claims
ledger, statistics, seeding, progress bars, the plotting style, the configuration idiom and the stored
reference runs. Nothing here imports a Part."""
