# expect: key_typo.yaml:2:1: unknown key 'ledz' in the marker set (did you mean 'leds'?)
ledz: []
