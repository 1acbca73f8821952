- id: encapverify-check
  name: encapverify check
  description: Decide every premise of Lemmas V.2, V.3 and V.5 for the changed parameter files.
  entry: encapverify check
  args: [--brief]
  language: python
  files: \.toml$
  exclude: ^(pyproject\.toml|.*/broken/.*)$
  require_serial: true
