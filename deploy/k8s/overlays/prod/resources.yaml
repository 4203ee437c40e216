apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: hyperlayout-coordinator
spec:
  template:
    spec:
      containers:
        - name: coordinator
          resources: {requests: {cpu: "2", memory: 4Gi}, limits: {memory: 8Gi}}
  # A StatefulSet's claim templates cannot change once it exists: size the volume before the
  # first apply (or resize the claim itself, where the storage class allows it).
  volumeClaimTemplates:
    - metadata: {name: data}
      spec:
        accessModes: [ReadWriteOnce]
        resources: {requests: {storage: 50Gi}}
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
          # Four slots; request = limit: the workers' CPUs are theirs alone.
          resources: {requests: {cpu: "4", memory: 2Gi}, limits: {cpu: "4", memory: 4Gi}}
