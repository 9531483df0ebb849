# expect: YAML syntax error 3
# yaml-cpp 0.7 looped on this one (a stray comma: LoadAll collected empty documents until memory ran out)
, name: deluca_panzer_2008
