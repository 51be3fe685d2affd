"""What a job needs while it runs, below the commands: interrupts that stop at safe points and keep what was
done (``interrupt``), the resource limits a job is checked against (``resources``), and run folders that are
claimed atomically and never reused (``run_folder``). The command-line parts (one-line refusals, argument
parsing, the preflight) are the apps' (``cerebellum_lab.guards``)."""
