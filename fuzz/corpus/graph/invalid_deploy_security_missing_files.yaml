# expect: deploy 'security'
# expect: is not usable
# expect: process 'ground': 
# expect: no_such_certs/identity_ca.pem: missing
# expect: no_such_certs/ground.key.pem: missing
# expect: scripts/osprey-dev certs
osprey: 1
name: deploy_security_missing_files
nodes:
  - {name: source, plugin: mock_source, rate: 50}
  - {name: sink, plugin: mock_sink, rate: 50}
connections:
  - {from: source.out, to: sink.in}
deploy:
  security: {dir: no_such_certs}
  processes: {ground: [source], air: [sink]}
