"""Stage 11, output: render a plan's files and write them into OUT atomically (DESIGN §2.1)."""
