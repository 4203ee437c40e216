# Workers: stateless; each opens one stream to the coordinator and takes one task per core.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: hyperlayout-worker
spec:
  replicas: 4
  selector: {matchLabels: {app: hyperlayout-worker}}
  template:
    metadata: {labels: {app: hyperlayout-worker}}
    spec:
      containers:
        - name: worker
          image: hyperlayout:latest
          args: ["worker", "--coordinator", "hyperlayout-coordinator:7070"]
          resources: {requests: {cpu: "2", memory: 1Gi}, limits: {cpu: "2"}}
