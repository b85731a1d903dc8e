# a list instead of a mapping
# expect: mapping
- name: x
- vehicle: pool_robot_60kg
