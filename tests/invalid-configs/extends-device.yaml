# expect: extends-device.yaml:3: extends: cannot read '/dev/zero': it is a character device
# Before, the loader read /dev/zero until memory ran out (bad_alloc).
extends: /dev/zero
