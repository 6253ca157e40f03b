"""Parts, actuators and catalogues: the bottom layer."""
