# expect: deploy security 'protection' must be encrypt or sign, got 'encrypted'
# expect: did you mean 'encrypt'
# expect: deploy_security_protection.yaml:13
osprey: 1
name: deploy_security_protection
nodes:
  - {name: source, plugin: mock_source, rate: 50}
  - {name: sink, plugin: mock_sink, rate: 50}
connections:
  - {from: source.out, to: sink.in}
deploy:
  security:
    protection: encrypted
    dir: certs
  processes: {ground: [source], air: [sink]}
