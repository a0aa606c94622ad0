# Source: docs/cases.md, LAB CC coating runs, uncoated mixtures for the coating experiments
# (LAB CC, section 4), row "25 %": 135 g small (VMD 1783 um) + 45 g large (VMD 2704 um).
extends: base.yaml
run:
  name: labcc-coating-25
  description: "LAB CC coating, 25 % large: 135 g of 1783 um + 45 g of 2704 um"
dem:
  insertion:
    size:
      mixture: {diameters: "1783e-6, 2704e-6", mass_fractions: "0.75, 0.25"}
