# expect: extends-twice.yaml:4: extends: given twice (first at line 3)
# Before, the second silently replaced nothing or everything, by order.
extends: ../../configs/default.yaml
extends: ../../configs/default.yaml
