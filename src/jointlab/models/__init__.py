"""Robots, references, controllers and physics: what a case is made of."""
