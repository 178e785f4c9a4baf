"""One package per paper: its model facts, checks, simulations and synthesis. Papers never import each other;
nothing below this layer imports a paper."""
