"""The fleet's friction map over Zenoh: segment encoding, the truck's on-disk outbox, the
district's store and the merge into a current map."""
