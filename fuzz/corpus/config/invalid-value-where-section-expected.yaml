# expect: value-where-section-expected.yaml:2: dem
dem: 5
