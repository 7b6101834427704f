"""The paper's validation campaign (section 4, Table 4), reproduced, executed in physics and ablated."""
