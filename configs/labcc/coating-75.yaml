# Source: docs/cases.md, LAB CC coating runs, uncoated mixtures for the coating experiments
# (LAB CC, section 4), row "75 %": 45 g small (VMD 1780 um) + 135 g large (VMD 2675 um).
extends: base.yaml
run:
  name: labcc-coating-75
  description: "LAB CC coating, 75 % large: 45 g of 1780 um + 135 g of 2675 um"
dem:
  insertion:
    size:
      mixture: {diameters: "1780e-6, 2675e-6", mass_fractions: "0.25, 0.75"}
