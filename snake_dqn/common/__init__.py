"""The bottom layer: what every other layer may use and which uses none of them: atomic file
output, figure saving, markdown tables, statistics over seeds, the one-line input error."""
