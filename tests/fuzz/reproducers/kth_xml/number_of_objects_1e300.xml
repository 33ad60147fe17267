<scenario><dimensions><length>1.6</length><width>0.8</width></dimensions><allObjects><numberOfObjects>1e300</numberOfObjects></allObjects></scenario>
