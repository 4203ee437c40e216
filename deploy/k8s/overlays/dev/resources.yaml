apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: hyperlayout-coordinator
spec:
  template:
    spec:
      containers:
        - name: coordinator
          resources: {requests: {cpu: 100m, memory: 256Mi}, limits: {memory: 1Gi}}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: hyperlayout-worker
spec:
  template:
    spec:
      containers:
        - name: worker
          # One slot.
          resources: {requests: {cpu: 250m, memory: 256Mi}, limits: {cpu: "1", memory: 1Gi}}
