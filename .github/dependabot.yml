# The actions of .github/workflows/ keep up with their releases, in one grouped pull request.
version: 2
updates:
  - package-ecosystem: "github-actions"
    directory: "/"
    schedule:
      interval: "monthly"
    groups:
      actions:
        patterns:
          - "*"
    # a release is taken once it is a week old
    cooldown:
      default-days: 7
